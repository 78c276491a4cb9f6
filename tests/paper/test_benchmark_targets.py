"""The benchmark runner's table of targets stated by the other issues: each target finds
the rows that check it, and a target that no row checks is flagged, not hidden."""

from __future__ import annotations

from benchmarks.__main__ import TARGETS, discover, target_coverage, to_markdown


def _row(module: str, name: str, target: str, met: bool) -> dict:
    return {"module": module, "name": name, "target": target, "met": met, "median_s": 1.0,
            "spread_s": 0.0, "repeats": 1, "baseline_median_s": None, "ratio": None}


def test_every_target_names_an_existing_module():
    modules = discover()
    assert {m for _, _, m, _, _ in TARGETS} <= set(modules)
    assert {issue for issue, *_ in TARGETS} == {"6", "7", "8", "9", "18", "19"}


def test_targets_are_met_not_met_or_missing():
    rows = [_row("bench_design", "J_f, one SC-3 vector, 560 models", "≤ 1 ms", True),
            _row("bench_design", "J_t (Hessenberg), SC-3", "≤ 30 ms", True),
            _row("bench_design", "J_t (1 thread), SC-3", "≤ 30 ms", False),
            _row("bench_convex", "convex SC-5 J_f", "≤  10 s on 2 cores", True)]
    by_target = {t["target"]: t for t in target_coverage(rows, {}, discover())}
    assert by_target["J_f of one parameter vector over the grid ≤ 1 ms"]["status"] == "met"
    jt = by_target["J_t ≤ 30 ms"]
    assert (jt["status"], jt["met"], jt["not_met"]) == ("not met", 1, 1)
    assert by_target["SC-5 by the convex method ≤ 10 s on 2 cores"]["status"] == "met"
    assert by_target["degree 6 (convex) ≤ 60 s"]["status"] == "no row"
    # a module that was not run is not reported as a missing row
    assert {t["status"] for t in target_coverage(rows, {}, ["bench_design"])
            if t["module"] == "bench_search"} == {"not run (--only)"}


def test_targets_table_is_in_the_markdown():
    results = {"generated": "now", "quick": True, "elapsed_s": 1.0, "rows": [], "errors": {},
               "coverage": [], "schema_problems": {}, "machine": {}, "load_after": None,
               "targets": target_coverage([], {}, discover())}
    md = to_markdown(results)
    assert "## Targets stated by the other issues" in md
    assert md.count("**no row**") == len(TARGETS)


def test_the_projection_sample_is_searched_after_its_parents():
    """The ≤ 5 / ≤ 6 projections time families as a real search runs them, after their
    parent families (the cold speed-up sample projected ≤ 5 at 713 s against the real
    run's 461 s): every parent of a sampled family comes before it, each family once."""
    from benchmarks.bench_search import draw, parent_families, with_parents
    from topologies import iter_families

    families = sorted(iter_families(4), key=lambda f: f.key)
    sample = draw(families, {3: 2, 4: 3})
    ordered = with_parents(sample, families)
    keys = [f.key for f in ordered]
    assert len(keys) == len(set(keys)) and keys[-len(sample):] == [f.key for f in sample]
    for f in sample:
        parents = parent_families([f], families)
        assert parents and all(keys.index(p.key) < keys.index(f.key) for p in parents)


def test_a_missed_speed_up_is_shown_beside_the_machines_ceiling():
    rows = [_row("bench_search", "search speed-up, 2 workers vs 1", "≥ 1.8×", False)
            | {"machine_parallel_ceiling": [1.73, 1.72]},
            _row("bench_design", "J_f, one SC-3 vector", "≤ 1 ms", True)]
    md = to_markdown({"rows": rows, "generated": "now", "quick": True, "elapsed_s": 1.0,
                      "errors": {}, "coverage": [], "targets": [], "schema_problems": {},
                      "machine": {}, "load_after": None})
    missed = md.split("## Not met")[1]
    assert "machine_parallel_ceiling [1.73, 1.72]" in missed and "J_f, one SC-3" not in missed


def test_the_cache_baseline_is_python_control_and_the_difference_is_per_response():
    """The frequency-cache benchmark's baseline recomputes what the cache holds (a second
    method: python-control per model), and a response that is 0 in exact arithmetic is
    compared on the input's grid-wide scale, not divided by its own rounding noise."""
    import numpy as np

    from benchmarks.bench_calibration import python_control_responses, relative_difference
    from synth.lti import FrequencyResponseSet
    from synth.plant.synthetic import synthetic_grid

    grid = synthetic_grid([0.0, 30.0], [10.0, 40.0])
    fr = FrequencyResponseSet.from_grid(grid)
    cached = np.stack([fr.G, fr.P_front, fr.P_rear], axis=-1)
    assert relative_difference(cached, python_control_responses(grid, fr.omega)) < 1e-9
    a = np.ones((2, 3, 1)) * np.array([0.0, 5.0])[:, None, None]
    b = a.copy()
    b[0] += 3e-12                                   # noise on a response that is 0
    assert relative_difference(b, a) < 1e-6
    b[1, 0, 0] *= 1.01
    assert abs(relative_difference(b, a) - 0.01) < 1e-12


def test_splice_replaces_only_the_rerun_modules_rows():
    from benchmarks.__main__ import splice

    def row(module, name, met):
        return {"module": module, "name": name, "met": met, "median_s": 1.0, "spread_s": 0.0,
                "repeats": 1, "target": "t"}

    previous = {"generated": "then", "quick": True, "elapsed_s": 10.0, "machine": {},
                "load_after": None, "rows": [row("bench_plant", "a", True), row("bench_family", "b", False)],
                "errors": {"bench_family": "Traceback ...\nCalledProcessError"}, "schema_problems": {}}
    new = {"generated": "now", "elapsed_s": 2.0, "load_after": [1, 1, 1],
           "rows": [row("bench_family", "b", True)], "errors": {}, "schema_problems": {}}
    out = splice(previous, new, ["bench_family"], ["bench_plant", "bench_family"], "a fix")
    assert [(r["module"], r["met"]) for r in out["rows"]] == [("bench_plant", True), ("bench_family", True)]
    assert out["errors"] == {} and out["summary"] == {"rows": 2, "met": 2, "not_met": 0}
    assert out["rerun"]["why"] == "a fix" and out["generated"] == "then"
    assert "Re-run at now" in to_markdown(out)
