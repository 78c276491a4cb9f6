"""Every subcommand prints JSON with ``--json`` and text without it, the same way for all:
the handler returns data and ``synth.cli.main`` prints it.

The table below names one small run of each subcommand; a subcommand missing from it
fails the coverage test, so a new command cannot skip the contract.
"""

from __future__ import annotations

import argparse
import json

import pytest

from synth.cli import build_parser, main, render_text

PLANT = ("--plant", "synthetic:small")


def _runs(tmp):
    """(command path, argv without --json, slow) for every subcommand."""
    return [
        (("network", "admittance"), ["network", "admittance", "s(k,c,b)", "--params",
                                     "k=100,c=5,b=0.1"], False),
        (("network", "info"), ["network", "info", "SC-4"], False),
        (("pr-test",), ["pr-test", "--num", "1,2,1", "--den", "1,3,2"], False),
        (("netlist",), ["netlist", "SC-3", "--params", "b=0.1699,k=194.1,c=5.744"], False),
        (("topologies",), ["topologies", "--max-elements", "3", "--count"], False),
        (("topologies", "draw"), ["topologies", "draw", "s(k,c)", "-o", f"{tmp}/d.svg"], False),
        (("evaluate",), ["evaluate", "SC-1", "--params", "c=6.944", "--criterion", "Jf", *PLANT],
         False),
        (("realize",), ["realize", "--num", "5.744,194.1472,0", "--den", "1,33.8,1142.44"],
         False),
        (("optimize",), ["optimize", "SC-2", "--criterion", "Jf", "--max-iter", "5", *PLANT],
         True),
        (("bound",), ["bound", "--criterion", "Jf", "--order", "1", "--quick", *PLANT], True),
        (("robustness",), ["robustness", "SC-1", "--params", "c=6.944", *PLANT], True),
        (("plant", "trim"), ["plant", "trim", "--params", "gsxr1000", "--roll", "0",
                             "--speed", "30"], True),
        (("plant", "modes"), ["plant", "modes", "--params", "sl2001", "--speed", "30"], True),
        (("plant", "build"), ["plant", "build", "--params", "sl2001", "--rolls", "0",
                              "--speeds", "20", "--workers", "1"], True),
        (("plant", "export"), ["plant", "export", "--params", "sl2001", "--rolls", "0",
                               "--speeds", "20", "-o", f"{tmp}/p.npz"], True),
        (("plant", "whipple"), ["plant", "whipple", "--speeds", "0,5"], True),
        # the family's grids are replaced by the synthetic family's (see the test below)
        (("plant", "family"), ["plant", "family", "-o", f"{tmp}/union.npz", "--jobs", "1"],
         False),
        (("plant", "calibrate"), ["plant", "calibrate", "--report", "--no-sensitivities",
                                  "--output", f"{tmp}/cal"], True),
        (("plant", "plot"), ["plant", "plot", "damper", "--output", f"{tmp}/plots"], True),
        (("search",), ["search", "--max-elements", "1", *PLANT, "--store", f"{tmp}/s.sqlite",
                       "--starts", "0", "--max-iter", "5", "--engine", "serial",
                       "--no-references"], True),
        (("search", "report"), None, True),          # run after "search", on its store
        (("paper",), ["paper", "--tiny", *PLANT, "--output", f"{tmp}/paper", "--jobs", "1",
                      "--no-progress"], True),
    ]


def _commands(parser: argparse.ArgumentParser, prefix=()) -> set[tuple[str, ...]]:
    """Every runnable command path of the parser (a command with actions and a handler of
    its own counts as one too)."""
    found = set()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                path = prefix + (name,)
                if sub.get_default("handler") is not None:
                    found.add(path)
                found |= _commands(sub, path)
    return found


def test_every_subcommand_is_in_the_table(tmp_path):
    listed = {path for path, _, _ in _runs(tmp_path)}
    assert _commands(build_parser()) == listed


def _json_run(capsys, argv):
    code = main([*argv, "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    return json.loads(captured.out)           # the whole of stdout is one JSON document


def _check(capsys, tmp_path, path, argv):
    data = _json_run(capsys, argv)
    assert isinstance(data, (dict, list)) and data
    code = main(argv)                         # and text without --json: not the JSON
    text = capsys.readouterr().out
    assert code == 0 and text.strip()
    with pytest.raises(json.JSONDecodeError):
        json.loads(text)
    return data


FAST = [(p, a) for p, a, slow in _runs("TMP") if not slow]
SLOW = [(p, a) for p, a, slow in _runs("TMP") if slow and a is not None]


def _argv(argv, tmp_path):
    return [a.replace("TMP", str(tmp_path)) for a in argv]


@pytest.mark.parametrize("path,argv", FAST, ids=[" ".join(p) for p, _ in FAST])
def test_json_and_text(capsys, tmp_path, path, argv, monkeypatch):
    if path == ("plant", "family"):
        # building the shipped family's 9 × 560-trim grids takes minutes: the command's
        # output is what is tested, on the 4-variant synthetic family
        import importlib.util
        from pathlib import Path

        import synth.family.problem as families

        where = Path(__file__).parent / "family" / "family_fixtures.py"
        spec = importlib.util.spec_from_file_location("family_fixtures", where)
        fixtures = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(fixtures)
        monkeypatch.setattr(families, "load_plant_family",
                            lambda path, workers=2: fixtures.synthetic_family())
    _check(capsys, tmp_path, path, _argv(argv, tmp_path))


@pytest.mark.slow
@pytest.mark.parametrize("path,argv", SLOW, ids=[" ".join(p) for p, _ in SLOW])
def test_json_and_text_slow(capsys, tmp_path, path, argv):
    data = _check(capsys, tmp_path, path, _argv(argv, tmp_path))
    if path == ("search",):
        report = _json_run(capsys, ["search", "report", "--store", f"{tmp_path}/s.sqlite"])
        assert "results" in report


def test_plant_params_gsxr1000_is_the_shipped_machine(capsys):
    """``--params gsxr1000`` is the calibrated machine users meet everywhere (the facts
    file of that name is not a parameter set)."""
    data = _json_run(capsys, ["plant", "trim", "--params", "gsxr1000", "--speed", "30"])
    assert data["params"] == "gsxr1000"
    same = _json_run(capsys, ["plant", "trim", "--params", "gsxr1000_params", "--speed", "30"])
    assert same == data


def test_text_listing_of_data():
    text = render_text({"J": 1.5, "stable": True, "worst": {"roll_deg": 45, "speed": 10.0},
                        "edges": [[0, 1, "k"]], "notes": []})
    assert text.splitlines() == ["J: 1.5", "stable: yes", "worst:", "  roll_deg: 45",
                                 "  speed: 10", "edges:", "  - [0, 1, k]", "notes: []"]
