"""``synth search`` and ``synth search report`` through :func:`synth.cli.main`."""

from __future__ import annotations

import json

import pytest

import search_fakes
from search_fakes import TOY
from synth.cli import build_parser, main
from synth.search import runner

# The toy optimiser is elementwise numpy: BLAS threading cannot change its results.
pytestmark = pytest.mark.filterwarnings("ignore:the (serial|thread-based dask) engine")


@pytest.fixture(autouse=True)
def fake_enumerator(monkeypatch):
    monkeypatch.setattr(runner, "enumerate_families", lambda spec: search_fakes.fake_families())


def run_cli(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_search_then_report_json(tmp_path, capsys):
    store = str(tmp_path / "r.sqlite")
    code, out, err = run_cli(capsys, "search", "--max-elements", "4", "--plant", "synthetic:small",
                             "--store", store, "--optimizer", TOY, "--starts", "1",
                             "--max-iter", "10", "--engine", "serial", "--json")
    assert code == 0, err
    summary = json.loads(out)
    assert summary["computed"] == summary["planned"] == len(search_fakes.NETWORKS) + 1
    assert summary["scope"]["criterion"] == "Jf"
    assert summary["scope"]["plant_version"].startswith("synthetic-")
    code, out, err = run_cli(capsys, "search", "report", "--store", store, "--top", "3",
                             "--out", str(tmp_path / "rep"), "--json")
    assert code == 0, err
    report = json.loads(out)
    assert len(report["results"]) == 3
    assert {"network", "J", "element_count", "counts", "worst", "beats_sc2"} <= set(report["results"][0])
    assert report["results"][0]["J"] == summary["best"][0]["J"]
    assert (tmp_path / "rep" / "J_vs_elements.png").exists()


def test_text_output(tmp_path, capsys):
    store = str(tmp_path / "r.sqlite")
    code, out, _ = run_cli(capsys, "search", "--max-elements", "3", "--plant", "synthetic:small",
                           "--store", store, "--optimizer", TOY, "--starts", "1",
                           "--max-iter", "5", "--engine", "serial", "--no-progress")
    assert code == 0 and "search complete" in out and "topologies/min" in out
    code, out, _ = run_cli(capsys, "search", "report", "--store", store)
    assert code == 0 and "rank" in out and "references: SC-1" in out


def test_search_needs_max_elements(tmp_path, capsys):
    code, _, err = run_cli(capsys, "search", "--store", str(tmp_path / "r.sqlite"))
    assert code == 2 and "--max-elements is required" in err


def test_unknown_plant_and_missing_store_are_one_line_errors(tmp_path, capsys):
    code, _, err = run_cli(capsys, "search", "--max-elements", "2", "--plant",
                           str(tmp_path / "nope.npz"), "--store", str(tmp_path / "r.sqlite"))
    assert code == 2 and "nope.npz" in err
    code, _, err = run_cli(capsys, "search", "report", "--store", str(tmp_path / "x.sqlite"))
    assert code == 2 and "no result store" in err


def test_plant_from_a_saved_grid(tmp_path, capsys, grid):
    grid.save(tmp_path / "g.npz")
    code, out, err = run_cli(capsys, "search", "--max-elements", "2", "--plant",
                             str(tmp_path / "g.npz"), "--store", str(tmp_path / "r.sqlite"),
                             "--optimizer", TOY, "--starts", "1", "--max-iter", "5",
                             "--engine", "serial", "--no-progress", "--json")
    assert code == 0, err
    assert json.loads(out)["scope"]["plant_version"] == grid.version


def test_help_teaches_with_examples():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices["search"]
    text = sub.format_help()
    assert "synth search --max-elements 3 --plant synthetic:small" in text and "synth search report" in text
    report = next(a for a in sub._actions if a.dest == "search_command").choices["report"]
    assert "--top" in report.format_help() and "SC-5" in report.format_help()


def test_no_parent_starts_reaches_the_spec(monkeypatch, tmp_path, capsys):
    seen = []

    def fake_run(spec, grid, store, **kwargs):
        seen.append(spec)
        raise SystemExit(0)

    monkeypatch.setattr(runner, "run_search", fake_run)
    for flag, expected in (([], True), (["--no-parent-starts"], False)):
        with pytest.raises(SystemExit):
            main(["search", "--max-elements", "2", "--plant", "synthetic:small",
                  "--store", str(tmp_path / "r.sqlite"), *flag])
        assert seen[-1].parent_starts is expected and seen[-1].uses_parent_starts is expected
