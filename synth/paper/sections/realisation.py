"""Section "Realised networks": the optimal admittances built as spring–damper–inerter
networks (:func:`synth.realize.realize`: method ``auto`` in full mode, the constructive
methods otherwise), drawn and exported as SPICE and
JSON netlists in ``networks/``.

Near-degenerate optima (a root far outside the design band, a nearly cancelling pair) are
first reduced within :data:`REDUCE_TOL` on the design band (``realize(..., reduce=...)``);
since realisation knows nothing of the motorcycle, this section re-evaluates J_f and
closed-loop stability of the reduced admittance on the plant and reports both beside the
original's."""

from __future__ import annotations

import json

import numpy as np

from synth.design import evaluate_admittance
from synth.errors import NotPositiveRealError, SynthError
from synth.lti import DESIGN_LOG10_RANGE
from synth.netlist import to_json_netlist
from synth.networks import SeriesParallelNetwork
from synth.paper.context import PaperContext, json_safe
from synth.paper.tables import Table, fmt
from synth.realize import realize as plain
from synth.realize.reduce import band_grid
from synth.realize.result import verify

TITLE = "Realised networks: drawings and netlists"


def _targets(ctx: PaperContext) -> dict:
    """The admittances worth building: SC-2 (J_f), SC-5 by the convex method (else by
    SQP), every point of the order-n curve above degree 2 (degree 2 is SC-5)."""
    wanted = ["SC-2 Jf", "SC-5 convex" if "SC-5 convex" in ctx.designs else "SC-5 Jf"]
    degrees = sorted((k for k in ctx.designs if k.startswith("PR degree")),
                     key=lambda k: int(k.split()[-1]))
    wanted += [d for d in degrees if int(d.split()[-1]) > 2]
    return {k: ctx.designs[k] for k in wanted if k in ctx.designs}


#: Constructive methods tried in quick and tiny modes (the catalogue search of "auto" is
#: the slow part of a realisation, so only full mode uses "auto").
FAST_METHODS = ("foster", "cauer", "bott-duffin", "bott-duffin-rpfg")
#: The transformerless general methods whose element counts the table reports beside the
#: chosen realisation (the yardstick any smaller network is measured against).
GENERAL_METHODS = ("bott-duffin", "bott-duffin-rpfg")
#: Networks with more elements than this get a netlist but no drawing (unreadable).
MAX_DRAWN_ELEMENTS = 30
#: The same for bridge (non-series-parallel) networks, whose drawings cross wires: the
#: 23-element degree-5 Bott–Duffin network of the full run was drawn with crossing wires
#: and labels that could be read as either of two elements; the 8-element SC-5 one is clear.
MAX_DRAWN_GRAPH_ELEMENTS = 12
#: Largest relative admittance change on the design band a reduction may cause: a
#: thousand times below the 0.1 % J_f differences the comparison tables resolve.  J_f, a
#: max of |W/(1 + Y H)|, moves by at most |Y H/(1 + Y H)| times that relatively (more only
#: near instability); the change measured on the plant is reported beside it.
REDUCE_TOL = 1e-6


def _series_parallel(network) -> bool:
    return isinstance(network, SeriesParallelNetwork)


def drawable(network, element_count: int) -> bool:
    """Whether the report draws a realised network (see :data:`MAX_DRAWN_ELEMENTS` and
    :data:`MAX_DRAWN_GRAPH_ELEMENTS`)."""
    if network is None:
        return False
    limit = MAX_DRAWN_ELEMENTS if _series_parallel(network) else MAX_DRAWN_GRAPH_ELEMENTS
    return element_count <= limit


def design_band() -> tuple[float, float]:
    """The J_f design band (rad/s), where the reduction must not change the admittance."""
    return 10.0 ** DESIGN_LOG10_RANGE[0], 10.0 ** DESIGN_LOG10_RANGE[1]


def realise(num, den, full: bool, reduce: float | None = REDUCE_TOL):
    """(chosen realisation, element count per general method or its error).

    The chosen one is ``realize(num, den, "auto")`` in full mode, else the smallest of
    :data:`FAST_METHODS`; each after reduction within ``reduce`` on the design band
    (None: none).
    """
    from functools import partial

    realize = partial(plain, reduce=reduce, band=design_band() if reduce else None)
    found, errors, counts = [], [], {}
    for method in FAST_METHODS if not full else GENERAL_METHODS:
        try:
            r = realize(num, den, method)
        except SynthError as exc:
            errors.append(str(exc))
            if method in GENERAL_METHODS:
                counts[method] = None
            continue
        found.append(r)
        if method in GENERAL_METHODS:
            counts[method] = r.element_count
    if full:
        return realize(num, den, "auto"), counts
    if not found:
        raise NotPositiveRealError("; ".join(errors))
    return min(found, key=lambda r: (r.element_count, r.verification_error)), counts


def plant_effect(ctx: PaperContext, r, num, den) -> dict:
    """J_f (and stability) on the plant of the original optimum and of the target the
    network realises (the reduced one, or the original again when nothing was reduced)."""
    out = {}
    for label, (n, d) in (("original", (num, den)), ("realised", r.target)):
        res = evaluate_admittance(np.asarray(n, float), np.asarray(d, float), None,
                                  ctx.problem, ctx.fr, "Jf")
        out[label] = {"Jf": float(res.J), "stable": bool(res.stable)}
    out["Jf_relative_change"] = (abs(out["realised"]["Jf"] - out["original"]["Jf"])
                                 / abs(out["original"]["Jf"]))
    return out


def _settings() -> dict:
    """The reduction's tolerance and band, stored with every row (the table note cites them)."""
    return {"tol": REDUCE_TOL, "band_rad_s": list(design_band())}


def _error_vs_original(r, num, den) -> float | None:
    """The network against the original optimum on the design band (largest relative
    error); for an exact target the same check as verification, on the band."""
    if r.reduction is not None:
        return r.original_error_band
    if r.network is None:
        return None

    return verify(r.network, r.values, num, den, omega=band_grid(design_band()))


def run(ctx: PaperContext) -> str:
    from synth.draw import draw_network

    ctx.networks_dir.mkdir(parents=True, exist_ok=True)
    rows, numbers, parts = [], {}, []
    for label, (num, den) in _targets(ctx).items():
        stem = "".join(ch if ch.isalnum() else "_" for ch in label).strip("_")
        try:
            r, counts = realise(num, den, ctx.settings.mode == "full")
        except SynthError as exc:
            numbers[label] = {"error": str(exc), "reduction_settings": _settings()}
            rows.append([label, "—", f"not realised: {exc}", None, None, None, None, "—",
                         None, None, None, None])
            continue
        effect = plant_effect(ctx, r, num, den)
        numbers[label] = r.to_dict() | {"general_method_element_counts": counts,
                                        "plant_effect": effect,
                                        "reduction_settings": _settings()}
        spice = ctx.networks_dir / f"{stem}.cir"
        spice.write_text(r.spice(stem))
        ctx.record(spice)
        if r.network is not None:
            js = ctx.networks_dir / f"{stem}.json"
            js.write_text(json.dumps(to_json_netlist(r.network, r.values), indent=2))
            ctx.record(js)
        if drawable(r.network, r.element_count):
            png = ctx.networks_dir / f"{stem}.png"
            draw_network(r.network, png, values=r.values)
            parts.append(ctx.image(png, f"{label}: {r.method} realisation, "
                                        f"{r.element_count} elements"))
        elif r.network is not None:
            parts.append(f"{label}: not drawn — a {r.element_count}-element "
                         f"{'series-parallel' if _series_parallel(r.network) else 'bridge'} "
                         "network would not be readable at page size; its netlists are below.\n")
        shown = (f"`{r.network_json() if r.network else r.description}`"
                 if r.element_count <= MAX_DRAWN_ELEMENTS else f"see [{ctx.relative(spice)}]"
                 f"({ctx.relative(spice)})")
        realised = r.target_realised + ("" if effect["realised"]["stable"] else ", UNSTABLE")
        rows.append([label, r.method, shown, r.element_count,
                     counts.get("bott-duffin"), counts.get("bott-duffin-rpfg"),
                     r.verification_error, realised, _error_vs_original(r, num, den),
                     effect["original"]["Jf"], effect["realised"]["Jf"],
                     effect["Jf_relative_change"]])
        if r.reduction is not None:
            parts.append(f"{label}: reduced before realisation — "
                         + "; ".join(s.describe() for s in r.reduction.applied)
                         + f". J_f {fmt(effect['original']['Jf'])} (original) → "
                           f"{fmt(effect['realised']['Jf'])} (reduced), relative change "
                           f"{fmt(effect['Jf_relative_change'])}; closed loop "
                           f"{'stable' if effect['realised']['stable'] else 'UNSTABLE'}.\n")
        values = (", ".join(f"{n} = {fmt(v)}" for n, v in r.values.items())
                  if r.element_count <= MAX_DRAWN_ELEMENTS else "in the netlist")
        parts.append(f"{label}: values {values} (k N·m/rad, c N·m·s/rad, b kg·m²); netlist "
                     f"[{ctx.relative(spice)}]({ctx.relative(spice)}).\n")
    ctx.results["realisation"] = json_safe(numbers)
    if not rows:
        return "No stabilising optimum was found, so there is nothing to realise.\n"
    how = ("method auto: smallest verified transformerless network" if ctx.settings.mode == "full"
           else "smallest of " + ", ".join(FAST_METHODS) + "; full mode adds the catalogue search")
    table = Table("realisations", f"Realised networks ({how})",
                  ["design", "method", "network", "elements", "Bott–Duffin elements",
                   "RPFG bridge elements", "verification error", "target",
                   "error vs original", "J_f original", "J_f realised", "J_f change"], rows,
                  note="Verification: the network's own admittance against the target at 200 "
                       "log-spaced frequencies (largest relative error). Bott–Duffin: the "
                       "classic transformerless construction; RPFG: with the Reza–Pantell–"
                       "Fialkow–Gerst bridge simplification (one reactive element fewer per "
                       "step where it applies); — : the method does not apply. Target: exact, "
                       "or reduced before realisation (near-degenerate roots or pole–zero "
                       f"pairs removed within {REDUCE_TOL:g} relative on the design band "
                       f"{design_band()[0]:.4g}–{design_band()[1]:.4g} rad/s; verification "
                       "error is then against the reduced target); error vs original: the "
                       "network against the original optimum on that band; J_f of the "
                       "original optimum and of the realised target on the plant, and its "
                       "relative change.")
    return "\n".join([ctx.table(table, "realisation")] + parts)
