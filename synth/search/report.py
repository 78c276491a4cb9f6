"""Rank a search's results against SC-1 … SC-5; Pareto front, plot, netlists of the winners.

Only results of one :class:`~synth.search.store.Scope` (plant version, criterion,
optimiser settings) are ever read together.  When the store holds several scopes the
caller must say which (``plant_version``, ``criterion``, ``settings_key``); an ambiguous
request is refused with the list of choices.

Marks on each ranked network (``None`` when the reference is not in the store):

* ``beats_sc2``  — J < J(SC-2);
* ``within_1pct_sc5`` — J ≤ 1.01 · J(SC-5);
* ``beats_sc5``  — J < J(SC-5) (possible only above McMillan degree 2).

The reference values are the stored ``reference`` rows, and for SC-1 … SC-4 whose families
were searched the family's own result (named "SC-k", optimised once with the study's hand
start among its starts): the same optimiser and settings as the search; SC-5 when stored.

Example::

    report = build_report("results.sqlite", top=20, out_dir="report/")
    report["results"][0]["network"], report["pareto"], report["plot"]
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from synth.errors import SynthError
from synth.netlist import to_json_netlist, to_spice
from synth.networks import parse
from synth.search.store import ResultRecord, ResultStore, Scope

REFERENCE_NAMES = ("SC-1", "SC-2", "SC-3", "SC-4", "SC-5")


class ReportError(SynthError, ValueError):
    """The store has nothing to report for the request, or the request is ambiguous."""


def build_report(store_path: str | Path, *, top: int = 20, plant_version: str | None = None,
                 criterion: str | None = None, settings_key: str | None = None,
                 out_dir: str | Path | None = None, winners: int | None = 5) -> dict[str, Any]:
    """The report as a JSON-serialisable dict; with ``out_dir`` also the PNG and netlists.

    Keys: ``scope``, ``settings``, ``references``, ``results`` (top ``top``, ranked),
    ``pareto``, ``best_per_element_count``, ``counts``, and with ``out_dir`` ``plot`` and
    ``winners`` (netlists and drawings of the ``winners`` best networks of the Pareto front:
    its lowest-J end, fewest elements first; ``winners=None``: the whole front).

    Parameters
    ----------
    store_path : str or Path
        The result store (opened read-only).
    top : int, optional
        Rows of the ranking.
    plant_version, criterion, settings_key : str, optional
        Which scope to report (default: the only one).
    out_dir : str or Path, optional
        Folder for the plot, netlists and drawings.
    winners : int, optional
        How many of the best networks to export.

    Returns
    -------
    dict
        Ranking, Pareto front, references and exported files.
    """
    if not Path(store_path).exists():
        raise ReportError(f"no result store at {store_path}")
    with ResultStore(store_path, readonly=True) as store:
        scope = choose_scope(store, plant_version, criterion, settings_key)
        records = store.results(scope, role="search")
        refs = {r.name: r for r in store.results(scope, role="reference")}
        # SC-1 … SC-4 searched as families are stored once, as search results named SC-k
        refs.update({r.name: r for r in records if r.name in REFERENCE_NAMES
                     and r.name not in refs})
        settings = store.settings_of(scope)
    ok = [r for r in records if r.status == "ok"]
    curve = {p["order"]: p["J"] for p in order_curve(refs)}
    ranked = [_row(i, r, refs, curve) for i, r in enumerate(ok, 1)]
    report = {
        "store": str(store_path), "scope": vars(scope), "settings": settings,
        "references": {name: _reference(refs.get(name)) for name in REFERENCE_NAMES},
        "reference_note": _reference_note(refs),
        "counts": {"ok": len(ok), "unstable": sum(r.status == "unstable" for r in records),
                   "failed": sum(r.status == "failed" for r in records)},
        "results": ranked[:top],
        "pareto": pareto_front(ranked),
        "best_per_element_count": best_per_element_count(ranked),
        "order_n_curve": order_curve(refs),
    }
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        report["plot"] = str(plot_j_against_elements(ranked, report["references"],
                                                     out / "J_vs_elements.png", scope,
                                                     report["order_n_curve"]))
        report["winners"] = export_winners(best_of_front(report["pareto"], winners), out)
    return report


def _reference_note(refs: dict[str, ResultRecord]) -> str:
    sc5 = refs.get("SC-5")
    if sc5 is None:
        how = "not in this store"
    else:
        how = (f"best of {sc5.detail.get('candidates', {'search optimiser': sc5.J})}, "
               f"winner: {sc5.detail.get('method', 'search optimiser')}")
    return ("SC-1…SC-4: the named networks optimised with the search's optimiser and "
            "settings (hand starts included; when their family is searched, the family's "
            f"result, optimised once); SC-5 (every PR biquadratic): {how}; order-n "
            "curve: convex method over PR admittances of degree ≤ n (upper bounds)")


def choose_scope(store: ResultStore, plant_version: str | None, criterion: str | None,
                 settings_key: str | None) -> Scope:
    """The one scope matching the filters; refuses none or several."""
    scopes = [s["scope"] for s in store.scopes()]
    matching = [s for s in scopes
                if (plant_version is None or s.plant_version == plant_version)
                and (criterion is None or s.criterion == criterion)
                and (settings_key is None or s.settings_key == settings_key)]
    if not matching:
        raise ReportError(f"no results in {store.path} for plant={plant_version}, "
                          f"criterion={criterion}, settings={settings_key}; stored: "
                          + (", ".join(_describe(s) for s in scopes) or "nothing"))
    if len(matching) > 1:
        raise ReportError("several result sets match; choose one with --plant-version, "
                          "--criterion and --settings: " + ", ".join(map(_describe, matching)))
    return matching[0]


def _describe(scope: Scope) -> str:
    return f"(plant {scope.plant_version}, {scope.criterion}, settings {scope.settings_key})"


def _reference(record: ResultRecord | None) -> dict[str, Any] | None:
    if record is None:
        return None
    return {"network": record.network, "J": record.J, "status": record.status,
            "params": record.params, "worst": record.worst,
            "method": record.detail.get("method", "search optimiser")}


def _ref_j(refs: dict[str, ResultRecord], name: str) -> float | None:
    r = refs.get(name)
    return r.J if r is not None and r.status == "ok" else None


def order_curve(refs: dict[str, ResultRecord]) -> list[dict[str, Any]]:
    """The stored order-n points: best J over PR admittances of degree ≤ n (upper bounds)."""
    points = [{"order": r.mcmillan_degree, "J": r.J, "status": r.status,
               "admittance": {"num": r.detail.get("numerator"), "den": r.detail.get("denominator")}}
              for name, r in refs.items() if name and name.startswith("order-")]
    return sorted(points, key=lambda p: p["order"])


def _row(rank: int, r: ResultRecord, refs: dict[str, ResultRecord],
         curve: dict[int, float | None]) -> dict[str, Any]:
    sc2, sc5 = _ref_j(refs, "SC-2"), _ref_j(refs, "SC-5")
    bound = curve.get(r.mcmillan_degree) if r.mcmillan_degree is not None else None
    return {"rank": rank, "network": r.network, "key": r.family_key, "J": r.J,
            "element_count": r.element_count,
            "counts": {"k": r.springs, "c": r.dampers, "b": r.inerters},
            "mcmillan_degree": r.mcmillan_degree, "worst": r.worst, "params": r.params,
            "beats_sc2": None if sc2 is None else r.J < sc2,
            "within_1pct_sc5": None if sc5 is None else r.J <= 1.01 * sc5,
            "beats_sc5": None if sc5 is None else r.J < sc5,
            "order_curve_J": bound,
            "vs_order_curve": None if not bound else r.J / bound}


def pareto_front(ranked: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Networks no other beats on both element count and J (fewest elements first)."""
    front, best = [], float("inf")
    for row in sorted(ranked, key=lambda r: (r["element_count"], r["J"], r["key"])):
        if row["J"] < best:
            front.append(row)
            best = row["J"]
    return front


def best_of_front(front: list[dict[str, Any]], count: int | None) -> list[dict[str, Any]]:
    """The ``count`` lowest-J networks of a Pareto front (``None``: all), fewest elements
    first.  J falls along the front, so they are its last ``count`` entries: the first
    ``count`` would be the fewest-element ones and leave out the best network."""
    return list(front) if count is None else front[len(front) - min(count, len(front)):]


def best_per_element_count(ranked: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """The lowest-J network of each element count (keys are counts as strings, for JSON)."""
    best: dict[str, dict[str, Any]] = {}
    for row in ranked:                       # ranked is J-ascending
        best.setdefault(str(row["element_count"]), row)
    return dict(sorted(best.items(), key=lambda kv: int(kv[0])))


def plot_j_against_elements(ranked: list[dict[str, Any]], references: dict[str, Any],
                            path: Path, scope: Scope,
                            order_curve_points: list[dict[str, Any]] = ()) -> Path:
    """PNG: J of every network against its element count, Pareto steps, SC lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    if ranked:
        ax.scatter([r["element_count"] for r in ranked], [r["J"] for r in ranked], s=12,
                   alpha=0.5, color="0.4", label="optimised networks")
        front = pareto_front(ranked)
        ax.step([r["element_count"] for r in front], [r["J"] for r in front], where="post",
                color="C3", lw=1.5, marker="o", label="Pareto front")
    lines = [(name, f"C{i}", references[name]["J"]) for i, name in enumerate(REFERENCE_NAMES)
             if references.get(name) and references[name]["J"] is not None]
    for _, colour, J in lines:
        ax.axhline(J, color=colour, ls="--", lw=1)
    curve = [p for p in order_curve_points if p["J"] is not None]
    if curve:
        ax.step([p["order"] for p in curve], [p["J"] for p in curve], where="post", color="k",
                ls=":", lw=1.2, label="order-n curve (PR, degree ≤ n; x = n)")
    ax.set_xlabel("number of elements")
    criterion = {"Jf": "J_f", "Jt": "J_t"}.get(scope.criterion, scope.criterion)
    ax.set_ylabel(f"{criterion} (dimensionless)")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.set_title(f"{criterion} against element count (plant {scope.plant_version})",
                 fontsize=9)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    _label_lines(ax, lines)          # after the layout: it spreads them in display units
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


#: Smallest vertical distance (points) between the reference lines' labels (fontsize 8).
LABEL_SPACING_PT = 9.0


def spread(positions: list[float], gap: float) -> list[float]:
    """``positions`` (any order) moved as little as possible so that neighbours are at
    least ``gap`` apart, keeping their order: clusters that would overlap are centred on
    their mean (so two labels of nearly equal J part symmetrically)."""
    order = sorted(range(len(positions)), key=lambda i: positions[i])
    clusters: list[list[int]] = []               # runs of labels placed as a block
    for i in order:
        clusters.append([i])
        while len(clusters) > 1:
            last, prev = clusters[-1], clusters[-2]
            centre = lambda c: sum(positions[j] for j in c) / len(c)  # noqa: E731
            low_prev = centre(prev) - gap * (len(prev) - 1) / 2
            low_last = centre(last) - gap * (len(last) - 1) / 2
            if low_last - (low_prev + gap * (len(prev) - 1)) >= gap:
                break
            clusters[-2:] = [prev + last]
    out = [0.0] * len(positions)
    for c in clusters:
        start = sum(positions[j] for j in c) / len(c) - gap * (len(c) - 1) / 2
        for k, j in enumerate(c):
            out[j] = start + k * gap
    return out


def _label_lines(ax, lines: list[tuple[str, str, float]]) -> None:
    """Name each horizontal reference line at the right edge, labels spread apart by
    :data:`LABEL_SPACING_PT` (SC-2 and SC-4 lie 0.3 apart on J_f and their labels
    overlapped), each joined to its line by a short leader when moved."""
    if not lines:
        return
    ax.get_ylim()                                 # fixes the autoscaled limits
    to_px, from_px = ax.transData.transform, ax.transData.inverted().transform
    gap = LABEL_SPACING_PT * ax.figure.dpi / 72.0
    ys = [float(to_px((0.0, J))[1]) for _, _, J in lines]
    for (name, colour, J), y in zip(lines, spread(ys, gap)):
        placed = float(from_px((0.0, y))[1])
        ax.annotate(name, (1.0, J), xycoords=("axes fraction", "data"),
                    xytext=(1.015, placed), textcoords=("axes fraction", "data"),
                    va="center", ha="left", color=colour, fontsize=8,
                    arrowprops=dict(arrowstyle="-", color=colour, lw=0.6,
                                    shrinkA=0, shrinkB=0) if abs(placed - J) > 0 else None)


def export_winners(rows: list[dict[str, Any]], out: Path) -> list[dict[str, Any]]:
    """SPICE and JSON netlists (and drawings when :mod:`synth.draw` exists) of ``rows``."""
    draw = _drawer()
    exported = []
    for i, row in enumerate(rows, 1):
        network = parse(row["network"])
        stem = out / f"winner{i}_{row['element_count']}el"
        name = f"winner{i}"
        Path(f"{stem}.cir").write_text(to_spice(network, row["params"], name=name))
        Path(f"{stem}.json").write_text(json.dumps(to_json_netlist(network, row["params"]),
                                                   indent=2))
        entry = {"network": row["network"], "J": row["J"], "spice": f"{stem}.cir",
                 "json_netlist": f"{stem}.json", "drawing": None}
        if draw is not None:
            draw(network, f"{stem}.svg", values=row["params"])
            entry["drawing"] = f"{stem}.svg"
        exported.append(entry)
    return exported


def _drawer():
    try:
        from synth.draw import draw_network
    except ImportError:
        return None
    return draw_network


def worst_text(worst: dict[str, Any]) -> str:
    """'45° 7 m/s 47.6 rad/s' from a worst-case dict (roll_deg, speed, omega)."""
    parts = []
    for key, unit in (("roll_deg", "°"), ("speed", " m/s"), ("omega", " rad/s")):
        if isinstance(worst.get(key), (int, float)):
            parts.append(f"{worst[key]:.3g}{unit}")
    return " ".join(parts) or "–"


def report_text(report: dict[str, Any]) -> str:
    """The ranking table and marks as plain text (what the CLI prints without --json)."""
    scope = report["scope"]
    refs = ", ".join(f"{n} {r['J']:.5g}" for n, r in report["references"].items()
                     if r and r["J"] is not None)
    lines = [f"plant {scope['plant_version']}  criterion {scope['criterion']}  "
             f"settings {scope['settings_key']}",
             f"references: {refs or 'none stored'}",
             f"{report['counts']['ok']} stable optima, {report['counts']['unstable']} "
             f"without a stable design, {report['counts']['failed']} failed", "",
             f"{'rank':>4}  {'J':>10}  {'n':>2} {'k':>2} {'c':>2} {'b':>2}  marks  "
             f"{'worst trim':<22} network"]
    for r in report["results"]:
        marks = "".join(m for m, on in (("2", r["beats_sc2"]), ("~", r["within_1pct_sc5"]),
                                         ("5", r["beats_sc5"])) if on)
        lines.append(f"{r['rank']:>4}  {r['J']:>10.5g}  {r['element_count']:>2} "
                     f"{r['counts']['k']:>2} {r['counts']['c']:>2} {r['counts']['b']:>2}  "
                     f"{marks:<5}  {worst_text(r['worst']):<22} {r['network']}")
    curve = ", ".join(f"n≤{p['order']}: {p['J']:.5g}" for p in report["order_n_curve"]
                      if p["J"] is not None)
    lines += ["", "marks: 2 beats SC-2, ~ within 1 % of SC-5, 5 beats SC-5",
              f"order-n curve (best PR admittance of degree ≤ n): {curve or 'not stored'}", "",
              "Pareto front (elements: J network):"]
    lines += [f"  {r['element_count']}: {r['J']:.5g}  {r['network']}" for r in report["pareto"]]
    if report.get("plot"):
        lines.append(f"plot: {report['plot']}")
    for w in report.get("winners", []):
        lines.append(f"netlist: {w['spice']}" + (f"  drawing: {w['drawing']}" if w["drawing"] else ""))
    return "\n".join(lines)
