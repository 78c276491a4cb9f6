"""The realisation pipeline behind :func:`synth.realize.realize`.

validate (non-PR refused) → optionally reduce a near-degenerate target → realise by the
chosen method → prune near-degenerate elements → merge same-kind elements; every stage is
verified against the target it realises.
"""


from __future__ import annotations

from dataclasses import replace
from typing import Callable, Sequence


from synth.errors import InfeasibleError, NotPositiveRealError, ParameterError, SynthError
from synth.networks import SeriesParallelNetwork
from synth.networks.tree import flatten
from synth.realize.bott_duffin import bott_duffin, bott_duffin_rpfg
from synth.realize.brune import brune
from synth.realize.catalogue import catalogue
from synth.realize.fit import polish
from synth.realize.ladder import cauer, foster
from synth.realize.merge import merge
from synth.realize.prune import prune
from synth.realize.rational import finalize
from synth.realize.reduce import band_grid, reduce_target
from synth.realize.result import VERIFY_RTOL, Realization, flywheel_note, verify
from synth.realize.target import prepare

#: Above this verification error (a tenth of the 1e-8 acceptance) a constructive result
#: is polished by least squares (see fit.polish).
POLISH_ABOVE = 1e-9

METHODS = ("auto", "foster", "foster1", "foster2", "cauer", "cauer1", "cauer2", "brune",
           "bott-duffin", "bott-duffin-rpfg", "catalogue")
#: Other accepted spellings.
ALIASES = {"bottduffin": "bott-duffin", "pantell": "bott-duffin-rpfg", "rpfg": "bott-duffin-rpfg",
           "bott-duffin-pantell": "bott-duffin-rpfg"}


def _tree_result(method: str, num, den, build: Callable) -> Realization:
    node, _, builder = build(num, den)
    node, values = finalize(flatten(node), builder)
    return _verified(method, SeriesParallelNetwork(node), values, num, den, [])


def _verified(method: str, network, values: dict, num, den, notes: list[str]) -> Realization:
    """The checked realisation, its values polished first if the match is not tight."""
    error = verify(network, values, num, den)
    if error > POLISH_ABOVE:
        # Root finding and polynomial division lose digits at every extraction step of a
        # high-degree function; a few Gauss–Newton steps on the built network restore them.
        values = polish(network, values, num, den)
        new_error = verify(network, values, num, den)
        notes.append(f"element values polished by least squares: verification error "
                     f"{error:.2e} -> {new_error:.2e}")
        error = new_error
    return _checked(Realization(network, values, method, error, (num, den), notes=notes))


def _rpfg_result(num, den) -> Realization:
    network, values, bridges = bott_duffin_rpfg(num, den)
    notes = [f"Bott–Duffin with the RPFG bridge simplification: {bridges} of the Bott–Duffin "
             f"steps became bridges, one reactive element fewer each ({network.element_count} "
             f"elements; classic Bott–Duffin {network.element_count + bridges})"]
    return _verified("bott-duffin-rpfg", network, values, num, den, notes)


def _checked(r: Realization) -> Realization:
    if not (r.verification_error <= VERIFY_RTOL):
        raise InfeasibleError(f"{r.method} realisation failed verification: relative error "
                              f"{r.verification_error:.3g} > {VERIFY_RTOL:g}: rounding accumulated "
                              "over the extraction steps of an ill-conditioned function (also: "
                              "poles or zeros within 1e-7 relative of the imaginary axis are "
                              "treated as lying on it, not accurate enough near such a "
                              "resonance); try another method")
    return r


def _foster(form: int):
    return lambda n, d: foster(n, d, form)


def _cauer(form: int):
    return lambda n, d: cauer(n, d, form)


def _best(results: list[Realization], errors: list[str], method: str) -> Realization:
    if not results:
        raise NotPositiveRealError(f"{method}: " + "; ".join(dict.fromkeys(errors)))
    # Fewest elements, then fewest reactive elements, then smallest verification error.
    return min(results, key=lambda r: (r.element_count, r.reactive_count, r.verification_error))


def _try_all(names: Sequence[str], num, den, method: str) -> Realization:
    results, errors = [], []
    for name in names:
        try:
            results.append(_realize_one(name, num, den))
        except SynthError as exc:
            errors.append(f"{name}: {exc}")
    return _best(results, errors, method)


def _realize_one(method: str, num, den) -> Realization:
    if method in ("foster1", "foster2"):
        return _tree_result(f"foster {'I' if method[-1] == '1' else 'II'}", num, den,
                            _foster(int(method[-1])))
    if method in ("cauer1", "cauer2"):
        return _tree_result(f"cauer {'I' if method[-1] == '1' else 'II'}", num, den,
                            _cauer(int(method[-1])))
    if method == "bott-duffin":
        return _tree_result("bott-duffin", num, den, bott_duffin)
    if method == "bott-duffin-rpfg":
        return _rpfg_result(num, den)
    if method == "brune":
        return _checked(brune(num, den))
    if method == "catalogue":
        return _checked(catalogue(num, den))
    raise ParameterError(f"unknown method {method!r}; choose from {list(METHODS)}")


def realize(num, den, method: str = "auto", notes: bool = True,
            catalogue_elements: int = 6, reduce: float | None = None,
            band: tuple[float, float] | None = None) -> Realization:
    """Realise Y(s) = num/den (coefficients highest power first, N·m·s/rad) as a network.

    ``catalogue_elements`` bounds the catalogue search of ``auto`` (the ``catalogue``
    method itself uses 6).  ``notes`` adds a flywheel-and-gearing note per inerter.

    ``reduce``: if given, a relative tolerance (e.g. 1e-6) for reducing a near-degenerate
    target first (:func:`synth.realize.reduce.reduce_target`: near-zero and near-infinite
    roots, near-cancelling pole–zero pairs, tiny end coefficients) within ``reduce`` over
    ``band`` = (ω_lo, ω_hi) rad/s (default: three decades either side of the median root
    magnitude).  If anything was reduced, the network realises the reduced target
    (verified against it as always, ≤ 1e-8), ``target_realised`` is ``"reduced"``, and
    ``original_error_band`` / ``original_error`` give its error against the original on the
    band and on the original's verification frequencies; else ``target_realised`` is
    ``"exact"``.  Whether the reduced admittance still does its job is the caller's to
    check.

    After realisation, elements of near-degenerate value are pruned
    (:mod:`synth.realize.prune`) and same-kind elements in series or parallel merged
    (:mod:`synth.realize.merge`), both re-verified.

    Raises :class:`NotPositiveRealError` naming the violated condition for non-PR input
    and when the chosen method does not cover the function.

    Parameters
    ----------
    num : array_like
        Numerator coefficients, highest power first.
    den : array_like
        Denominator coefficients, highest power first.
    method : str, optional
        One of ``METHODS`` (or an alias in ``ALIASES``); ``"auto"``: the smallest
        verified transformerless result.
    notes : bool, optional
        Add a flywheel-and-gearing note per inerter.
    catalogue_elements : int, optional
        Largest network the ``auto`` method's catalogue search tries.
    reduce : float, optional
        Relative tolerance for reducing a near-degenerate target first; None: no
        reduction.
    band : tuple of float, optional
        (ω_lo, ω_hi) in rad/s over which ``reduce`` is measured.

    Returns
    -------
    Realization
        The verified network, its element values and notes.

    Raises
    ------
    NotPositiveRealError
        For a target that is not positive-real, or a method that does not cover it.
    """
    method = method.lower().replace("_", "-")
    method = ALIASES.get(method, method)
    if method not in METHODS:
        raise ParameterError(f"unknown method {method!r}; choose from {list(METHODS)}")
    num, den = prepare(num, den)
    reduction = None
    if reduce is not None:
        reduction = reduce_target(num, den, reduce, band)
        num, den = reduction.num, reduction.den
    if method == "foster":
        result = _try_all(("foster1", "foster2"), num, den, "foster")
    elif method == "cauer":
        result = _try_all(("cauer1", "cauer2"), num, den, "cauer")
    elif method == "auto":
        result = _auto(num, den, catalogue_elements)
    else:
        result = _realize_one(method, num, den)
    result = merge(prune(result))  # near-degenerate extractions leave removable elements
    if reduction is not None:
        result = _against_original(result, reduction)
    if notes:
        result.notes.extend(flywheel_note(n, v) for n, v in result.values.items() if n[0] == "b")
    return result


def _against_original(result: Realization, reduction) -> Realization:
    """Attach the reduction and the network's errors against the original target."""
    skipped = [s.describe() for s in reduction.steps if not s.applied]
    if not reduction.reduced:
        note = (f"target realised exactly: nothing to reduce within {reduction.tol:g} on "
                f"{reduction.band[0]:.4g}–{reduction.band[1]:.4g} rad/s")
        return replace(result, notes=[*result.notes, note, *skipped])
    orig = reduction.original
    if result.network is None:                       # Brune with transformers: no network
        on_band = reduction.error
        overall = None
    else:
        on_band = verify(result.network, result.values, *orig, omega=band_grid(reduction.band))
        overall = verify(result.network, result.values, *orig)
    note = (f"realised a REDUCED target (tol {reduction.tol:g} on {reduction.band[0]:.4g}–"
            f"{reduction.band[1]:.4g} rad/s): "
            + "; ".join(s.describe() for s in reduction.applied)
            + f". Network vs reduced target {result.verification_error:.2e}; vs the original "
              f"on the band {on_band:.2e}"
            + (f", over the original's verification frequencies {overall:.2e}"
               if overall is not None else ""))
    return replace(result, reduction=reduction, original_error_band=on_band,
                   original_error=overall, notes=[*result.notes, note, *skipped])


def _auto(num, den, catalogue_elements: int) -> Realization:
    """Smallest verified transformerless realisation among all methods.

    The constructive methods run first; the catalogue then searches only networks smaller
    than the best of them (and at most ``catalogue_elements``), since it can only win by
    being smaller.
    """
    results, errors = [], []
    for name in ("foster1", "foster2", "cauer1", "cauer2", "brune", "bott-duffin", "bott-duffin-rpfg"):
        try:
            r = _realize_one(name, num, den)
        except SynthError as exc:
            errors.append(f"{name}: {exc}")
            continue
        if not r.needs_transformer:
            results.append(r)
    limit = min([catalogue_elements] + [r.element_count - 1 for r in results])
    if limit >= 1:
        try:
            results.append(_checked(catalogue(num, den, max_elements=limit)))
        except SynthError as exc:
            errors.append(f"catalogue (up to {limit} elements): {exc}")
    best = _best(results, errors, "auto")
    tried = ", ".join(f"{r.method} {r.element_count}" for r in results)
    best.notes.append(f"auto: element counts of the verified transformerless results: {tried}"
                      f" (catalogue searched up to {limit} elements)")
    return best

