"""``synth paper`` in tiny mode on the synthetic plant: every artefact is written, every
table reads back to the computed results, and every number of the report is computed."""

from __future__ import annotations

import csv
import json
import math
import re

import numpy as np
import pytest

from synth.design.criteria import evaluate_network
from synth.design.parameterization import design_target
from synth.design.plant_source import load_plant
from synth.paper import PLAN, build_paper
from synth.paper.findings import findings, sc2_best_of_four, wobble_limits_jf
from synth.paper.report import prepare_output
from synth.paper.tables import Table, fmt

PLANT = "synthetic:small"


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    result = build_paper(out, mode="tiny", plant=PLANT, jobs=1, progress=False)
    results = json.loads((out / "results.json").read_text())
    return out, result, results, (out / "report.md").read_text()


def test_every_section_runs_and_is_timed(paper):
    out, result, results, report = paper
    assert result.errors == {}
    assert list(result.seconds) == list(PLAN)
    assert set(results["timings_s"]) == set(PLAN)
    assert report.count("\n## ") == len(PLAN) + 2          # contents + sections + how made


def test_expected_figures_and_tables_exist(paper):
    out = paper[0]
    figures = {p.stem.split("_")[0] for p in (out / "figures").glob("*.png")}
    for fig in ("fig05", "fig06", "fig07", "fig08", "fig09", "fig10", "fig12", "fig14", "fig15",
                "fig16", "fig20", "fig21", "fig23", "fig24", "fig25", "fig27", "fig29", "fig30"):
        assert fig in figures, fig
    for table in ("table1_parameters", "table2_hand_designs", "table3_jt", "table4_jf",
                  "table5_stable_ranges", "sc5_convex", "order_n_curve", "search_top",
                  "realisations", "timings"):
        assert (out / "tables" / f"{table}.md").exists(), table
        assert (out / "tables" / f"{table}.csv").exists(), table
    assert list((out / "networks").glob("*.cir")) and list((out / "networks").glob("*.png"))
    assert (out / "search" / "J_vs_elements.png").exists()


def test_fig30_plant_sensitivities_are_recomputable(paper):
    """Fig 30's numbers equal a direct call with a freshly built perturbed plant."""
    from dataclasses import asdict

    from synth.design.robustness import plant_parameter_sensitivities
    from synth.paper.sections.robustness import SYNTHETIC_FRONT_END
    from synth.plant.synthetic import SyntheticParameters, synthetic_grid

    _, _, results, _ = paper
    fig = results["robustness"]["plant_sensitivities"]
    assert fig["results"] and set(fig["labels"]) == set(SYNTHETIC_FRONT_END)
    name, res = next(iter(fig["results"].items()))
    roll, speed = fig["trim"]["roll_deg"], fig["trim"]["speed"]
    params = results["optimised"]["networks"][name]["Jf"]["params"]
    base = asdict(SyntheticParameters())
    direct = plant_parameter_sensitivities(
        lambda p: synthetic_grid((roll,), (speed,), SyntheticParameters(**p)),
        {n: base[n] for n in SYNTHETIC_FRONT_END}, ["steer_stiffness"], name, params)
    assert res["sensitivities"]["steer_stiffness"]["delta_zeta"] == pytest.approx(
        direct["sensitivities"]["steer_stiffness"]["delta_zeta"], rel=1e-9)


def test_every_link_and_artefact_resolves(paper):
    out, _, results, report = paper
    for target in re.findall(r"\]\(([^)#]+)\)", report):
        assert (out / target).exists(), target
    for png in (out / "figures").glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 2000


def _markdown_table(report: str, title: str) -> list[list[str]]:
    start = report.index(f"**{title}**")
    lines = report[start:].splitlines()[2:]
    rows = []
    for line in lines:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows[2:]                                      # header and rule


def test_tables_read_back_to_the_results(paper):
    out, _, results, report = paper
    for name, t in results["tables"].items():
        with open(out / "tables" / f"{name}.csv", newline="") as f:
            csv_rows = list(csv.reader(f))
        assert csv_rows[0] == t["columns"]
        md_rows = _markdown_table(report, t["title"])
        assert len(csv_rows) - 1 == len(t["rows"]) == len(md_rows), name
        for row, csv_row, md_row in zip(t["rows"], csv_rows[1:], md_rows):
            for value, cell, md in zip(row, csv_row, md_row):
                if isinstance(value, float):
                    assert float(cell) == value
                assert md == fmt(value).replace("|", "\\|") or md == fmt(value), (name, md, value)


def test_tables_3_and_4_are_the_optimiser_results(paper):
    out, _, results, _ = paper
    grid, fr = load_plant(PLANT)
    by_key = {(r["network"], r["criterion"]): r for r in results["optimised"]["rows"]}
    for name, criterion in (("table3_jt", "Jt"), ("table4_jf", "Jf")):
        t = results["tables"][name]
        for row in t["rows"]:
            r = by_key[(row[0], criterion)]
            assert row[2] == (r["J"] if r["stable"] else None)
            assert row[3:6] == [r["roll_deg"], r["speed"], r["omega"]]
            if r["stable"] and row[0] != "SC-5":     # re-evaluate independently
                target = design_target(row[0])
                ev = evaluate_network(target.network, r["params"], grid, fr, criterion)
                assert math.isclose(ev.J, row[2], rel_tol=1e-9)


IDENTIFIERS = re.compile(
    r"^\d+\. |`[^`]*`|\]\([^)]*\)|SC-\d|Figs? \d+(?:[–-]\d+)?(?: and \d+)?|Tables? \d(?:[–-]\d)?|"
    r"J_[tf]|order-n|PR degree|omega\d|zeta\d|[kcb]\d|s²|\bn ≤|\bω\d|\bζ\d")
NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e[+-]\d+)?")


def _computed_strings(obj, out: set[str]) -> None:
    if isinstance(obj, dict):
        for v in obj.values():
            _computed_strings(v, out)
    elif isinstance(obj, list):
        for v in obj:
            _computed_strings(v, out)
    elif isinstance(obj, bool) or obj is None:
        return
    elif isinstance(obj, (int, float)):
        for digits in (3, 4):
            out.add(fmt(obj, digits))
        if isinstance(obj, float) and obj.is_integer():
            out.add(str(int(obj)))
    elif isinstance(obj, str):
        out.update(NUMBER.findall(obj))


def test_every_number_in_the_report_is_in_the_results(paper):
    _, _, results, report = paper
    known: set[str] = set()
    _computed_strings(results, known)
    body = report[report.index("## Contents"):]
    unexplained = []
    for line in body.splitlines():
        if line.startswith("#"):
            continue
        text = IDENTIFIERS.sub(" ", line)
        unexplained += [n for n in NUMBER.findall(text) if n not in known]
    assert unexplained == []


def test_findings_follow_the_numbers():
    def results(J2, J3, J5, mode="wobble"):
        nets = {}
        for name, J in (("SC-1", 30.0), ("SC-2", J2), ("SC-3", J3), ("SC-4", 29.0), ("SC-5", J5)):
            e = {"J": J, "stable": True, "mode": mode, "worst": {"omega": 50.0}}
            nets[name] = {"Jt": dict(e), "Jf": dict(e)}
        return {"optimised": {"networks": nets}}

    assert sc2_best_of_four(results(20.0, 25.0, 19.5)).holds is True
    assert sc2_best_of_four(results(26.0, 25.0, 19.5)).holds is False      # SC-3 better
    assert sc2_best_of_four(results(20.0, 25.0, 15.0)).holds is False      # far from SC-5
    assert wobble_limits_jf(results(20.0, 25.0, 19.5, mode="weave")).holds is False
    unstable = results(20.0, 25.0, 19.5)
    unstable["optimised"]["networks"]["SC-2"]["Jf"]["stable"] = False
    assert sc2_best_of_four(unstable).holds is None
    assert all(f.holds is None for f in findings({}))


def test_table_formats_and_output_guard(tmp_path):
    t = Table("t", "T", ["a", "b"], [["x", 1.23456789], ["y", None]])
    assert t.markdown().splitlines()[2] == "| x | 1.235 |"
    assert t.csv().splitlines()[1:] == ["x,1.23456789", "y,"]
    (tmp_path / "README.md").write_text("the folder's own documentation")
    prepare_output(tmp_path)                     # README only: a report folder, README kept
    assert (tmp_path / "README.md").exists()
    (tmp_path / "keep.txt").write_text("not a report")
    with pytest.raises(FileExistsError):
        prepare_output(tmp_path)


def test_cli_registers_paper():
    from synth.cli import build_parser

    args = build_parser().parse_args(["paper", "--tiny", "--plant", PLANT, "--output", "x"])
    assert args.tiny and args.plant == PLANT and args.output == "x"


def test_run_times_state_cpu_and_load(paper):
    """Each section has a wall time, a CPU time and the load at its end, in the report's
    timing table and in results.json (the documented run times come from these)."""
    out, result, results, report = paper
    assert list(result.cpu_seconds) == list(PLAN) and set(results["cpu_s"]) == set(PLAN)
    assert all(t >= 0 for t in result.cpu_seconds.values())
    assert results["total_cpu_s"] == pytest.approx(sum(results["cpu_s"].values()))
    # the sections do real work: their CPU time is a sizeable part of their wall time, on a
    # loaded machine of its share of the CPUs (load L on C CPUs leaves one process ~C/L)
    load = results["load_average"]
    busiest = max([load["start"], *load["per_section_end"].values(), 1.0])
    share = min(1.0, load["cpu_count"] / busiest)
    assert results["total_cpu_s"] > 0.2 * share * results["total_s"]
    assert set(results["load_average"]["per_section_end"]) == set(PLAN)
    timings = results["tables"]["timings"]
    assert timings["columns"][1:] == ["wall time (s)", "CPU time (s)", "load average at the end"]
    assert timings["rows"][-1][2] == pytest.approx(results["total_cpu_s"])
    made = report[report.index("## How this was made"):]
    assert results["how_made"]["command"] in made and "Work per mode" in made
    modes = results["tables"]["modes"]
    assert modes["columns"] == ["setting", "full", "quick", "tiny (this run)"]


def test_convex_section_runs_no_second_sqp(paper, monkeypatch, tmp_path):
    """The convex section takes every SQP optimum from Table 4 (the "optimised" results):
    with SQP disabled it still writes SC-2 … SC-5 and the order curve, equal to the run's."""
    import synth.design.sqp as sqp_module
    from synth.paper.context import PaperContext
    from synth.paper.sections import convex
    from synth.paper.settings import settings_for

    def no_sqp(*args, **kwargs):
        raise AssertionError("the convex section ran SQP a second time")

    import synth.design.convex.optimize as convex_optimize

    monkeypatch.setattr(sqp_module, "optimize_network", no_sqp)
    monkeypatch.setattr(convex_optimize, "optimize_network", no_sqp)     # its own binding
    _, _, results, _ = paper
    grid, fr = load_plant(PLANT)
    ctx = PaperContext(grid=grid, fr=fr, plant=results["plant_info"],
                       settings=settings_for("tiny", jobs=1), out=tmp_path,
                       results={"optimised": results["optimised"]})
    convex.run(ctx)
    again, first = ctx.results["convex"], results["convex"]
    assert "error" not in again["order_curve"]
    assert [p["J"] for p in again["order_curve"]["points"]] == pytest.approx(
        [p["J"] for p in first["order_curve"]["points"]], rel=1e-9)
    for name in convex.FIXED:
        assert "error" in again["fixed_structure"][name] or (
            again["fixed_structure"][name]["J"] <= again["fixed_structure"][name]["sqp_J"]
            * (1 + 1e-9))


def test_large_bridge_networks_are_not_drawn_but_small_ones_and_ladders_are():
    """The full run's 23-element degree-5 Bott–Duffin drawing crossed wires and mixed up
    labels; the 8-element SC-5 bridge and a 20-element ladder stay readable."""
    from synth.networks import GraphNetwork, parse
    from synth.paper.sections.realisation import MAX_DRAWN_GRAPH_ELEMENTS, drawable

    ladder = parse("s(k1,p(k2,s(k3,p(k4,s(k5,p(k6,s(k7,p(k8,s(k9,p(k10,s(k11,p(k12,s(k13,"
                   "p(k14,s(k15,p(k16,s(k17,p(k18,s(k19,k20)))))))))))))))))))")
    bridge = parse("s(k1,p(c1,b1))").to_graph()
    assert isinstance(bridge, GraphNetwork)
    assert drawable(ladder, 20) and drawable(bridge, 8)
    assert not drawable(bridge, MAX_DRAWN_GRAPH_ELEMENTS + 1) and not drawable(bridge, 23)
    assert not drawable(None, 3)


def test_wobble_limits_jf_counts_every_tied_worst_case():
    """At a minimax optimum two trims can tie (plant v2's J_f-optimal damper: the (45, 15)
    wobble and the (0, 75) weave within 1e-8): the wobble limits J_f there too."""
    nets = {name: {"Jf": {"J": 30.0, "stable": True, "mode": "wobble", "modes": ["wobble"],
                          "worst": {"omega": 50.0}}} for name in ("SC-1", "SC-2", "SC-3",
                                                                   "SC-4", "SC-5")}
    nets["SC-1"]["Jf"].update(mode="weave", modes=["weave", "wobble"])
    assert wobble_limits_jf({"optimised": {"networks": nets}}).holds is True
    nets["SC-1"]["Jf"].update(modes=["weave"])
    assert wobble_limits_jf({"optimised": {"networks": nets}}).holds is False


def test_unknown_paper_mode_is_a_synth_error_naming_the_modes():
    # it raised a bare ValueError, which the CLI does not turn into a clean message
    from synth.errors import SynthError
    from synth.paper.settings import settings_for

    with pytest.raises(SynthError, match="full.*quick.*tiny.*'fast'"):
        settings_for("fast")


def test_plant_sensitivity_probes_do_not_warn_of_unrealisable_wheels():
    # a 0.01 % rise of a thin-disc wheel's spin inertia printed a RealisabilityWarning
    # during every paper run
    import warnings

    from synth.calibration.parameter_set import parameters_of
    from synth.paper.sections.robustness import _quiet
    from synth.plant.params import RealisabilityWarning
    from synth.plant.perturb import read, with_values

    params = parameters_of()
    spin = read(params, "front.spin_inertia")
    probe = lambda values: with_values(params, values)  # noqa: E731
    with pytest.warns(RealisabilityWarning):
        probe({"front.spin_inertia": spin * 1.0001})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _quiet(probe)({"front.spin_inertia": spin * 1.0001})
