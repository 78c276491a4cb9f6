"""Element values of a fixed network that match a target admittance (least squares).

Used to solve a catalogue network's values and to polish the last digits of a
constructive realisation whose extraction steps lost accuracy.  Unknowns are the
logarithms of the element values (so they stay positive); residuals are the relative
complex errors (Y_net(jω) − Y(jω))/|Y(jω)| at the verification frequencies, split into
real and imaginary parts.  The Jacobian is by forward differences evaluated in one
vectorised call of :meth:`Network.frequency_response`.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from synth.networks import Network, SeriesParallelNetwork
from synth.realize.nodal import NodalEvaluator
from synth.realize.result import verification_frequencies

_STEP = 1e-7  # forward-difference step in log-value: √eps-sized, for a well-scaled residual


def _values(x: np.ndarray) -> np.ndarray:
    # Clip log-values so a wild Levenberg–Marquardt trial step stays finite and positive
    # (e^±300 spans far beyond any physical element); the fit then simply fails.
    return np.exp(np.clip(x, -300.0, 300.0))


def _residual_functions(network: Network, num, den, omega: np.ndarray, evaluate=None):
    if evaluate is None:
        evaluate = network.frequency_response
    sj = 1j * omega
    target = np.polyval(num, sj) / np.polyval(den, sj)
    weight = 1.0 / np.abs(target)

    def residual(x: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            y = evaluate(_values(x)[None, :], omega)[0]
            err = np.nan_to_num((y - target) * weight, nan=1e6, posinf=1e6, neginf=-1e6)
        return np.concatenate([err.real, err.imag])

    def jacobian(x: np.ndarray) -> np.ndarray:
        n = x.size
        points = _values(x[None, :] + _STEP * np.vstack([np.zeros(n), np.eye(n)]))
        with np.errstate(all="ignore"):
            y = evaluate(points, omega) * weight
            d = np.nan_to_num((y[1:] - y[0]) / _STEP)
        return np.concatenate([d.real, d.imag], axis=1).T

    return residual, jacobian


def fit_values(network: Network, num, den, start: np.ndarray, omega=None,
               max_nfev: int = 200, evaluate=None) -> tuple[dict[str, float], float]:
    """Least-squares element values from ``start`` (values, element_names order).

    ``evaluate(values (n_vec, n_elem), omega) -> Y (n_vec, n_freq)`` defaults to the
    network's own frequency response.  Returns (values, max relative error on ``omega``).
    """
    omega = verification_frequencies(num, den) if omega is None else omega
    residual, jacobian = _residual_functions(network, num, den, omega, evaluate)
    x0 = np.log(np.asarray(start, dtype=float))
    sol = least_squares(residual, x0, jac=jacobian, method="lm", xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=max_nfev)
    r = residual(sol.x)
    err = float(np.max(np.hypot(r[: omega.size], r[omega.size:])))
    return dict(zip(network.element_names, _values(sol.x).tolist())), err


def polish(network: Network, values: dict[str, float], num, den) -> dict[str, float]:
    """Refine ``values`` towards an exact match; returns the better of old and new."""
    evaluate = None
    if not isinstance(network, SeriesParallelNetwork):
        # spanning-tree enumeration is exponential in the size; nodal analysis is not

        evaluate = NodalEvaluator(network).response
    omega = verification_frequencies(num, den)
    residual, _ = _residual_functions(network, num, den, omega, evaluate)
    start = np.array([values[n] for n in network.element_names])
    before = residual(np.log(start))
    new, err = fit_values(network, num, den, start, omega, max_nfev=50, evaluate=evaluate)
    old_err = float(np.max(np.hypot(before[: omega.size], before[omega.size:])))
    return new if err < old_err else values


def screen_starts(evaluate, num, den, starts: np.ndarray, omega: np.ndarray,
                  iterations: int) -> tuple[np.ndarray, np.ndarray]:
    """A few Levenberg–Marquardt steps from many starts at once (a cheap screen).

    ``evaluate(values (n_vec, n_elem), omega) -> Y (n_vec, n_freq)``; ``starts`` is
    (n_starts, n_elem) of positive values.  All starts and their forward-difference
    perturbations are evaluated in one vectorised call per step, so screening S starts
    costs ``iterations`` calls instead of about 2·S·``iterations`` for separate runs.
    Returns (values (n_starts, n_elem), max relative error per start on ``omega``).
    """
    sj = 1j * np.asarray(omega, float)
    target = np.polyval(num, sj) / np.polyval(den, sj)
    weight = 1.0 / np.abs(target)
    x = np.log(np.asarray(starts, dtype=float))
    n_starts, n = x.shape
    mu = np.full(n_starts, 1e-2)

    def residuals(xs: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            y = evaluate(_values(xs), omega)
            err = np.nan_to_num((y - target) * weight, nan=1e6, posinf=1e6, neginf=-1e6)
        return np.clip(np.concatenate([err.real, err.imag], axis=-1), -1e6, 1e6)

    eye = np.concatenate([np.zeros((1, n)), np.eye(n)])[None]

    def with_jacobian(xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # The point and its n forward-difference neighbours in one call: a trial step that
        # is accepted comes with its Jacobian already computed.
        rr = residuals((xs[:, None, :] + _STEP * eye).reshape(-1, n)).reshape(n_starts, n + 1, -1)
        return rr[:, 0], np.swapaxes((rr[:, 1:] - rr[:, :1]) / _STEP, 1, 2)

    r, jac = with_jacobian(x)
    for _ in range(iterations):
        jtj = np.einsum("sri,srj->sij", jac, jac)
        jtr = np.einsum("sri,sr->si", jac, r)
        damp = mu[:, None, None] * (np.diagonal(jtj, axis1=1, axis2=2)[:, :, None] * np.eye(n)
                                    + 1e-12 * np.eye(n))
        with np.errstate(all="ignore"):
            step = np.nan_to_num(np.linalg.solve(jtj + damp, jtr[..., None])[..., 0])
        trial = x - step
        r_trial, jac_trial = with_jacobian(trial)
        better = np.sum(r_trial**2, axis=1) < np.sum(r**2, axis=1)
        x = np.where(better[:, None], trial, x)
        r = np.where(better[:, None], r_trial, r)
        jac = np.where(better[:, None, None], jac_trial, jac)
        mu = np.where(better, mu / 3.0, mu * 4.0)
    m = omega.size
    return _values(x), np.max(np.hypot(r[:, :m], r[:, m:]), axis=1)
