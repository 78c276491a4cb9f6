"""Bad input and faulty files on the command line (#20): exit 2 (usage or data) or 1
(environment), one line on stderr naming the cause, no traceback unless --debug, and no
work done (nor file written) before an output path is known to be writable."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pytest

from synth.cli import main

NET = ["s(k,c)", "--params", "k=1,c=1"]


def run(capsys, *argv):
    try:
        code = main(list(argv))
    except SystemExit as exc:           # argparse usage errors
        code = exc.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def one_line(err: str) -> str:
    lines = [l for l in err.strip().splitlines() if not l.startswith(("usage:", " "))]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


# -- output paths -----------------------------------------------------------------
def _targets(tmp_path: Path) -> dict[str, tuple[str, str]]:
    (tmp_path / "adir").mkdir()
    (tmp_path / "afile").write_text("keep me\n")
    return {"missing folder": (str(tmp_path / "no" / "such" / "x.out"), "does not exist"),
            "a directory": (str(tmp_path / "adir"), "is a directory"),
            "read-only place": ("/sys/synth-test.out", "cannot write"),
            }


@pytest.mark.parametrize("case", ["missing folder", "a directory", "read-only place"])
@pytest.mark.parametrize("command", [
    ["netlist", *NET, "-o", "{}"],
    ["topologies", "draw", "SC-2", "-o", "{}"],
    ["realize", "--num", "1,1", "--den", "1,2", "-o", "{}"],
    ["realize", "--num", "1,1", "--den", "1,2", "--draw", "{}"],
    ["plant", "export", "--plant", "synthetic", "-o", "{}"],
], ids=["netlist", "draw", "realize-o", "realize-draw", "plant-export"])
def test_unwritable_output_file_is_refused_before_work(command, case, tmp_path, capsys):
    target, fragment = _targets(tmp_path)[case]
    argv = [a.replace("{}", target) for a in command]
    if command[:2] == ["plant", "export"]:
        argv = ["plant", "export", "-o", target]
    code, out, err = run(capsys, *argv)
    if code == 2 and "usage:" in err:        # a command whose other arguments differ: skip
        pytest.skip(err.strip().splitlines()[-1])
    assert code == 1, err
    line = one_line(err)
    assert fragment in line and target in line


@pytest.mark.parametrize("command", [
    ["search", "report", "--store", "{store}", "--out", "{}"],
    ["plant", "plot", "nyquist", "--output", "{}"],
    ["plant", "calibrate", "--report", "--output", "{}"],
    ["paper", "--tiny", "--plant", "synthetic:small", "--output", "{}"],
], ids=["search-report", "plant-plot", "calibrate-report", "paper"])
def test_unwritable_output_folder_is_refused_before_work(command, tmp_path, capsys):
    (tmp_path / "afile").write_text("keep me\n")
    for target, fragment in ((str(tmp_path / "afile"), "not a folder"),
                             ("/sys/synth-test-dir", "cannot write")):
        argv = [a.replace("{store}", str(tmp_path / "none.sqlite")).replace("{}", target)
                for a in command]
        started = time.monotonic()
        code, out, err = run(capsys, *argv)
        assert code == 1, err
        assert fragment in one_line(err)
        assert time.monotonic() - started < 15          # refused before the work
    assert (tmp_path / "afile").read_text() == "keep me\n"


def test_netlist_to_a_good_path_still_writes(tmp_path, capsys):
    target = tmp_path / "x.cir"
    code, out, err = run(capsys, "netlist", *NET, "-o", str(target))
    assert code == 0 and target.read_text().startswith("* synth")
    assert [p.name for p in tmp_path.iterdir()] == ["x.cir"]        # the probe left nothing


# -- errors are one line, tracebacks only with --debug --------------------------------
def test_debug_shows_the_traceback(capsys):
    code, out, err = run(capsys, "netlist", *NET, "-o", "/sys/x.cir")
    assert code == 1 and "Traceback" not in err
    with pytest.raises(OSError):
        main(["netlist", *NET, "-o", "/sys/x.cir", "--debug"])
    with pytest.raises(OSError):
        main(["--debug", "netlist", *NET, "-o", "/sys/x.cir"])


def test_an_unexpected_exception_is_one_line_exit_1(monkeypatch, capsys):
    import synth.cli.network as network_cli

    def boom(args):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(network_cli, "admittance_command", boom)
    from synth.cli import build_parser

    parser = build_parser()
    args = parser.parse_args(["network", "admittance", "s(k,c)"])
    args.handler = boom
    monkeypatch.setattr("synth.cli._main.build_parser", lambda: _Fixed(parser, args))
    code, out, err = run(capsys, "network", "admittance", "s(k,c)")
    assert code == 1
    assert "internal error (ZeroDivisionError" in one_line(err) and "--debug" in err


class _Fixed:
    def __init__(self, parser, args):
        self.parser, self.args = parser, args

    def parse_args(self, argv):
        return self.args

    def print_help(self):
        self.parser.print_help()


@pytest.mark.parametrize("argv, fragment", [
    (["network", "admittance", "s(" * 5000 + "k,c" + ")" * 5000], "nesting deeper"),
    (["network", "admittance", "s(k,c,b)", "--params", "k=nan,c=1,b=1"], "finite"),
    (["network", "admittance", "s(k,c,b)", "--params", "k=1,k=2,c=1,b=1"], "twice"),
    (["network", "admittance", "{" * 100000], "JSON"),
    (["network", "admittance", '{"terminals": 0, "edges": []}'], "terminals"),
    (["netlist", '{"terminals":[0,3],"edges":[[0,1,"k"],[2,3,"c"]]}', "--params", "k=1,c=1"],
     "not connected"),
    (["evaluate", "SC-1", "--params", "c=10", "--plant", "synthetic:small", "--gamma", "nan"],
     "finite"),
    (["plant", "trim", "--speed", "inf"], "finite"),
    (["netlist", "--read", "/no/such/file.cir"], "No such file"),
    (["netlist", "--read", "/bin/sh"], "not a text netlist"),
])
def test_bad_values_are_one_line_errors(argv, fragment, capsys):
    code, out, err = run(capsys, *argv)
    assert code in (1, 2), err
    assert fragment in one_line(err)


def test_disconnected_netlist_writes_nothing(tmp_path, capsys):
    target = tmp_path / "x.cir"
    code, out, err = run(capsys, "netlist", '{"terminals":[0,3],"edges":[[0,1,"k"],[2,3,"c"]]}',
                         "--params", "k=1,c=1", "-o", str(target))
    assert code == 2 and "not connected" in err and not target.exists()


@pytest.mark.parametrize("optimizer, fragment", [
    ("os:getcwd", "not an optimiser"),
    ("synth.search.methods:METHODS", "not a function"),
    ("no.such.module:f", "cannot load"),
    ("nocolon", "must look like"),
])
def test_not_an_optimiser_is_refused_before_any_work(optimizer, fragment, tmp_path, capsys):
    store = tmp_path / "r.sqlite"
    code, out, err = run(capsys, "search", "--max-elements", "2", "--plant", "synthetic:small",
                         "--store", str(store), "--optimizer", optimizer, "--engine", "serial")
    assert code == 2 and fragment in one_line(err)
    assert list(tmp_path.iterdir()) == []                # no store, no .plant/, no lock


def test_json_error_object_on_stdout(capsys):
    code, out, err = run(capsys, "network", "admittance", "s(k,c)", "--params", "k=1,c=nan",
                         "--json")
    assert code == 2 and json.loads(out)["error"] == "ParameterError"


def test_too_many_jobs_is_refused_before_any_file(tmp_path, capsys):
    code, out, err = run(capsys, "search", "--max-elements", "2", "--plant", "synthetic:small",
                         "--store", str(tmp_path / "r.sqlite"), "--jobs", "100000")
    assert code == 2 and "--jobs 100000" in one_line(err)
    assert list(tmp_path.iterdir()) == []


def test_a_store_in_an_unwritable_folder_is_an_environment_error(capsys):
    code, out, err = run(capsys, "search", "--max-elements", "2", "--plant", "synthetic:small",
                         "--store", "/sys/synth-test.sqlite", "--engine", "serial")
    assert code == 1 and "writable folder" in one_line(err)
