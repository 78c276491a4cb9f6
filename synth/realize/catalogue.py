"""Catalogue realisation: the smallest enumerated network that realises the target.

Networks come from :func:`topologies.iter_networks`, smallest first; an exact structure
filter keeps the candidates whose admittance can equal the target (directly or through a
pole–zero cancellation), and their element values are found numerically.

How it works: ``docs/design_notes.md``, "The catalogue realisation".
"""

from __future__ import annotations

import math

import numpy as np

from synth.errors import InfeasibleError, NotPositiveRealError
from synth.networks import Kind, Network, SeriesParallelNetwork
from synth.networks.tree import Element, Series
from synth.poly import strip_common_s, trim_leading
from synth.realize.fit import fit_values, screen_starts, polish
from synth.realize.nodal import NodalEvaluator
from synth.realize.rational import Immittance, frequency_scale
from synth.realize.result import VERIFY_RTOL, Realization, verification_frequencies, verify
import topologies

STARTS = 4
ACCEPT_RTOL = 1e-8
SEED = 8
MAX_NFEV = 200
SHORT_NFEV = 12
REGULARISE = 1e-5
MAX_ELEMENTS = 6
_SUPPORT_RTOL = 1e-9  # a generic coefficient below this (relative) is structurally zero
#: A cancelling candidate's short run must bring the largest relative frequency-response
#: error below this to be continued (an exact match heads there within a dozen steps).
SHORT_ACCEPT = 0.1
#: An element further than this from its natural scale (decades) is a short/open circuit.
DEGENERATE_DECADES = 6.0


def support(num: np.ndarray, den: np.ndarray, scale_w: float = 1.0) -> tuple:
    """(nonzero pattern of num, of den), highest power first, after balancing by scale_w."""
    def pattern(p: np.ndarray) -> tuple[bool, ...]:
        n = p.size - 1
        weights = np.abs(p) * scale_w ** np.arange(n, -1, -1, dtype=float)
        return tuple(bool(w > _SUPPORT_RTOL * weights.max()) for w in weights)
    return pattern(num), pattern(den)


def generic_support(network: Network, rng: np.random.Generator) -> tuple:
    # Values near 1 keep the coefficients balanced (scale 1).  For generic values the only
    # structural common factor of num and den is a power of s, which is always stripped.
    values = np.exp(rng.uniform(-0.5, 0.5, len(network.element_names)))
    if isinstance(network, SeriesParallelNetwork):
        num, den = _tree_coefficients(network.root, dict(zip(network.element_names, values)))
        num, den = strip_common_s(trim_leading(num), trim_leading(den))
    else:
        num, den = NodalEvaluator(network).coefficients(values, reduce=False)
    return support(num, den)


def _tree_coefficients(node, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """(num, den) of a series-parallel tree by the conductance rules (np.convolve: fast)."""
    if isinstance(node, Element):
        return node.kind.admittance_poly(values[node.name])
    parts = [_tree_coefficients(c, values) for c in node.children]
    if isinstance(node, Series):  # impedances add: work with (den, num)
        parts = [(d, n) for n, d in parts]
    num, den = parts[0]
    for n2, d2 in parts[1:]:
        num, den = np.polyadd(np.convolve(num, d2), np.convolve(n2, den)), np.convolve(den, d2)
        num, den = strip_common_s(num, den)
    return (den, num) if isinstance(node, Series) else (num, den)


def _coefficient_residual(network: Network, num, den):
    """Residuals log(network coefficient ratio) − log(target ratio) on the common support.

    Every coefficient of a network's numerator and denominator is a sum of products of
    element values (a posynomial), so in log-values these residuals are smooth and close to
    linear far from the solution — a much better landscape than frequency-response errors.
    """
    evaluator = NodalEvaluator(network)
    radius = frequency_scale(num, den)
    generic = np.exp(np.random.default_rng(SEED).uniform(-0.5, 0.5, network.element_count))
    p0, q0 = evaluator.raw_coefficients(generic * _natural(network, num, den), radius)
    tol = 1e-9 * max(np.abs(p0).max(), np.abs(q0).max())
    shift = int(min(np.flatnonzero(np.abs(p0[0]) > tol)[0], np.flatnonzero(np.abs(q0[0]) > tol)[0]))
    n_num, n_den = len(num), len(den)
    t_num, t_den = np.asarray(num)[::-1], np.asarray(den)[::-1]  # lowest power first
    mask_num, mask_den = t_num != 0, t_den != 0
    lead = n_den - 1
    target = np.concatenate([np.log(np.abs(t_num[mask_num] / t_den[lead])),
                             np.log(np.abs(t_den[mask_den][:-1] / t_den[lead]))])

    def logs(values: np.ndarray) -> np.ndarray:
        p, q = evaluator.raw_coefficients(values, radius)
        p = np.abs(p[:, shift:shift + n_num]) + 1e-300
        q = np.abs(q[:, shift:shift + n_den]) + 1e-300
        ql = q[:, lead:lead + 1]
        return np.concatenate([np.log(p[:, mask_num] / ql), np.log(q[:, mask_den][:, :-1] / ql)],
                              axis=1) - target

    def residual(x: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            return np.nan_to_num(logs(np.exp(np.clip(x, -300, 300))[None, :])[0], nan=1e3)

    def jacobian(x: np.ndarray) -> np.ndarray:
        n = x.size
        with np.errstate(all="ignore"):
            r = logs(np.exp(np.clip(x[None, :] + 1e-7 * np.vstack([np.zeros(n), np.eye(n)]),
                                    -300, 300)))
            return np.nan_to_num((r[1:] - r[0]) / 1e-7).T

    return residual, jacobian


def _natural(network: Network, num, den) -> np.ndarray:
    w = frequency_scale(num, den)
    y = abs(np.polyval(num, 1j * w) / np.polyval(den, 1j * w))
    natural = {Kind.SPRING: y * w, Kind.DAMPER: y, Kind.INERTER: y / w}
    return np.array([natural[e.kind] for e in network.elements])


def solve_values(network: Network, num, den, seed: int = SEED):
    """Best (values, error) for ``network`` against num/den over the seeded starts.

    Levenberg–Marquardt on the log-coefficient residuals from ``STARTS`` scrambled-Halton
    starts within ±1.5 decades of the natural scales; the error returned is the relative
    frequency-response error at 24 frequencies (the 200-point check follows on acceptance).
    """
    from scipy.optimize import least_squares
    from scipy.stats import qmc

    residual, jacobian = _coefficient_residual(network, num, den)
    base = _natural(network, num, den)
    unit = qmc.Halton(d=base.size, scramble=True, seed=seed).random(STARTS)
    omega = verification_frequencies(num, den, points=24)
    sj = 1j * omega
    target = np.polyval(num, sj) / np.polyval(den, sj)
    evaluate = NodalEvaluator(network).response
    best = (None, math.inf)
    # More unknowns than coefficient equations (a non-minimal network): a weak pull
    # REGULARISE·(x − x_start) makes the problem well-posed for Levenberg–Marquardt; it
    # biases the match by about REGULARISE² (1e-10), which the polish step removes.
    square = residual(np.log(base)).size >= base.size
    for start in np.log(base[None, :] * 10 ** (3.0 * unit - 1.5)):
        fun, jac = residual, jacobian
        if not square:
            fun = lambda x, x0=start: np.concatenate([residual(x), REGULARISE * (x - x0)])
            jac = lambda x: np.vstack([jacobian(x), REGULARISE * np.eye(x.size)])
        # A short run first: starts that are not heading for an exact match are dropped.
        sol = least_squares(fun, start, jac=jac, method="lm", max_nfev=SHORT_NFEV)
        if np.max(np.abs(sol.fun)) > 0.1:
            continue
        sol = least_squares(fun, sol.x, jac=jac, method="lm", xtol=1e-15, ftol=1e-15,
                            gtol=1e-15, max_nfev=MAX_NFEV)
        if np.max(np.abs(sol.fun[: len(sol.fun) if square else -base.size])) > 1e-3:
            continue  # not converging to an exact match: the next start
        values = np.exp(np.clip(sol.x, -300, 300))
        with np.errstate(all="ignore"):
            err = float(np.max(np.abs(evaluate(values[None, :], omega)[0] - target) / np.abs(target)))
        if err < best[1]:
            best = (dict(zip(network.element_names, values.tolist())), err)
        if err <= ACCEPT_RTOL:
            break
    return best


def _low_order(pattern: tuple[bool, ...]) -> int:
    """Multiplicity of s = 0 in a support pattern (trailing structural zeros)."""
    nz = [i for i, present in enumerate(pattern) if present]
    return len(pattern) - 1 - nz[-1] if nz else len(pattern)


def cancellation_degree(network_support: tuple, target_support: tuple) -> int | None:
    """Degree d of the common factor g the network needs to reach the target, or None.

    0 when the supports are equal (an exact candidate); d ≥ 1 when the network's
    numerator and denominator degrees both exceed the target's by d and the
    multiplicities of s = 0 agree (a cancelling candidate, see the module docstring);
    None when the network cannot realise the target at any positive values.
    """
    if network_support == target_support:
        return 0
    (p, q), (n, m) = network_support, target_support
    d = len(p) - len(n)
    if d < 1 or len(q) - len(m) != d:
        return None
    if _low_order(p) != _low_order(n) or _low_order(q) != _low_order(m):
        return None
    return d


def candidates(num, den, max_elements: int = MAX_ELEMENTS, series_parallel_only: bool = False,
               cancellation: bool = True, **filters):
    """(network, d) pairs, smallest networks first, that can realise num/den.

    d is :func:`cancellation_degree` (0: exact candidate; ≥ 1: the admittance must cancel a
    common factor of degree d).  Within one element count exact candidates come first;
    ``cancellation=False`` yields exact candidates only.  ``filters`` go to
    :func:`topologies.iter_networks` (e.g. ``min_elements``, ``max_per_kind={"c": 2}``,
    ``max_reactive``).
    """
    f = Immittance.make(num, den, "Y")
    target = support(f.num, f.den, frequency_scale(f.num, f.den))
    rng = np.random.default_rng(SEED)
    size, cancelling = 0, []
    for network in topologies.iter_networks(max_elements, series_parallel_only=series_parallel_only,
                                            **filters):
        if network.element_count != size:
            yield from cancelling
            size, cancelling = network.element_count, []
        d = cancellation_degree(generic_support(network, rng), target)
        if d == 0:
            yield network, 0
        elif d is not None and cancellation:
            cancelling.append((network, d))
    yield from cancelling


def solve_values_cancelling(network: Network, num, den, seed: int = SEED):
    """Best (values, error) for a cancelling candidate (see the module docstring).

    Levenberg–Marquardt on the relative frequency-response error at 24 verification
    frequencies (insensitive to a common factor, unlike coefficient ratios) from the same
    ``STARTS`` scrambled-Halton starts as :func:`solve_values`; (None, inf) when no start
    reaches an exact, non-degenerate match.
    """
    from scipy.stats import qmc

    base = _natural(network, num, den)
    unit = qmc.Halton(d=base.size, scramble=True, seed=seed).random(STARTS)
    omega = verification_frequencies(num, den, points=24)
    evaluate = NodalEvaluator(network).response
    # All starts screened together on every other frequency (one vectorised evaluation per step), then only the
    # promising ones are run to convergence.
    screened, errors = screen_starts(evaluate, num, den, base[None, :] * 10 ** (3.0 * unit - 1.5),
                                     omega[::2], SHORT_NFEV)
    best = (None, math.inf)
    for i in np.argsort(errors):
        if not errors[i] <= SHORT_ACCEPT:
            break
        values, err = fit_values(network, num, den, screened[i], omega, max_nfev=MAX_NFEV,
                                 evaluate=evaluate)
        x = np.array([values[n] for n in network.element_names])
        if np.max(np.abs(np.log10(x / base))) > DEGENERATE_DECADES:
            continue  # an element went to a short or an open circuit: a smaller network
        if err < best[1]:
            best = (values, err)
        if err <= ACCEPT_RTOL:
            break
    return best


def catalogue(num, den, max_elements: int = MAX_ELEMENTS, series_parallel_only: bool = False,
              cancellation: bool = True, **filters) -> Realization:
    """Smallest network up to ``max_elements`` elements realising num/den.

    ``cancellation=False`` searches exact candidates only (the networks whose generic
    admittance has the target's support); ``filters`` restrict the enumeration (see
    :func:`candidates`).
    """
    f = Immittance.make(num, den, "Y")
    tried = {0: 0, 1: 0}
    for network, d in candidates(f.num, f.den, max_elements, series_parallel_only, cancellation,
                                 **filters):
        tried[min(d, 1)] += 1
        solve = solve_values if d == 0 else solve_values_cancelling
        values, err = solve(network, f.num, f.den)
        if values is None or err > ACCEPT_RTOL:
            continue

        values = polish(network, values, f.num, f.den)
        error = verify(network, values, f.num, f.den)
        if error > VERIFY_RTOL:
            continue
        notes = [f"catalogue: first of the enumerated networks (up to {max_elements} elements) "
                 f"to fit; {tried[0]} exact and {tried[1]} cancelling candidate(s) solved"]
        if d:
            notes.append(f"catalogue: the network's generic admittance has degree "
                         f"{degree_of_support(network)}; at these values a common factor of "
                         f"degree {d} cancels (pole–zero cancellation)")
        return Realization(network, values, "catalogue", error, (f.num, f.den), notes=notes)
    what = "exact or cancelling" if cancellation else "exact"
    if tried[0] + tried[1] == 0:
        raise NotPositiveRealError(f"catalogue: no network of at most {max_elements} elements can "
                                   f"realise the target ({what} candidates: none)")
    raise InfeasibleError(f"catalogue: none of the {tried[0]} exact and {tried[1]} cancelling "
                          f"candidate networks of at most {max_elements} elements fits the target "
                          "(values searched numerically from seeded starts)")


def degree_of_support(network: Network) -> int:
    """McMillan degree of the network's generic admittance."""
    num, den = generic_support(network, np.random.default_rng(SEED))
    return max(len(num), len(den)) - 1
