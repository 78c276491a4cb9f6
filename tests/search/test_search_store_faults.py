"""Fault injection on the result store (#20): files that are not ours are refused with one
line and left byte for byte as they were; reports open stores read-only; one search per
store, the second refused at once naming the first."""

from __future__ import annotations

import hashlib
import os
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

import search_fakes
from search_fakes import TOY
from synth.cli import main
from synth.search import runner
from synth.search.store import (APPLICATION_ID, ResultStore, StoreError, StoreInUseError,
                                StoreLock)

pytestmark = pytest.mark.filterwarnings("ignore:the (serial|thread-based dask) engine")

SEARCH = ["--max-elements", "4", "--plant", "synthetic:small", "--optimizer", TOY,
          "--starts", "1", "--max-iter", "5", "--engine", "serial", "--no-progress"]


@pytest.fixture(autouse=True)
def fake_enumerator(monkeypatch):
    monkeypatch.setattr(runner, "enumerate_families", lambda spec: search_fakes.fake_families())


def _good_store(folder: Path, capsys) -> Path:
    path = folder / "good.sqlite"
    assert main(["search", *SEARCH, "--store", str(path)]) == 0
    capsys.readouterr()
    return path


def _zero_byte(folder, capsys):
    p = folder / "s.sqlite"
    p.write_bytes(b"")
    return p


def _garbage(folder, capsys):
    p = folder / "s.sqlite"
    p.write_bytes(b"this is a text file, not a database\n" * 40)
    return p


def _foreign(folder, capsys):
    p = folder / "s.sqlite"
    con = sqlite3.connect(p)
    con.execute("CREATE TABLE customers (id INTEGER PRIMARY KEY, name TEXT)")
    con.execute("INSERT INTO customers VALUES (1, 'ada')")
    con.commit()
    con.close()
    return p


def _foreign_with_our_table_names(folder, capsys):
    p = folder / "s.sqlite"
    con = sqlite3.connect(p)
    for t in ("meta", "runs", "results", "plans"):
        con.execute(f"CREATE TABLE {t} (x)")
    con.execute("PRAGMA application_id=1234")
    con.commit()
    con.close()
    return p


def _wrong_schema(folder, capsys):
    p = _good_store(folder, capsys)
    con = sqlite3.connect(p)
    con.execute("UPDATE meta SET value='99' WHERE name='schema_version'")
    con.commit()
    con.execute("PRAGMA journal_mode=DELETE")
    con.close()
    return p


def _truncated(folder, capsys):
    good = _good_store(folder, capsys)
    con = sqlite3.connect(good)                       # fold the WAL in, then cut the file
    con.execute("PRAGMA journal_mode=DELETE")
    con.close()
    p = folder / "s.sqlite"
    p.write_bytes(good.read_bytes()[:8192])
    return p


def _directory(folder, capsys):
    p = folder / "s.sqlite"
    p.mkdir()
    return p


FAULTS = {"zero-byte": _zero_byte, "not-sqlite": _garbage, "foreign-sqlite": _foreign,
          "foreign-with-our-table-names": _foreign_with_our_table_names,
          "wrong-schema-version": _wrong_schema, "truncated": _truncated,
          "directory": _directory}


def _fingerprint(path: Path) -> str | None:
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None


@pytest.mark.parametrize("command", ["search", "report"])
@pytest.mark.parametrize("fault", list(FAULTS))
def test_a_store_that_is_not_ours_is_refused_and_left_unchanged(fault, command, tmp_path,
                                                                capsys):
    path = FAULTS[fault](tmp_path, capsys)
    before = _fingerprint(path)
    beside = set(os.listdir(tmp_path))
    argv = (["search", *SEARCH, "--store", str(path)] if command == "search"
            else ["search", "report", "--store", str(path)])
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert str(path) in err and "--store" in err
    assert _fingerprint(path) == before                   # not one byte changed
    assert set(os.listdir(tmp_path)) == beside            # no .plant/, .lock, -wal, -shm


def test_report_opens_read_only(tmp_path, capsys):
    path = _good_store(tmp_path, capsys)
    con = sqlite3.connect(path)
    con.execute("PRAGMA journal_mode=DELETE")       # so the file alone holds everything
    con.close()
    before = _fingerprint(path)
    assert main(["search", "report", "--store", str(path), "--json"]) == 0
    capsys.readouterr()
    assert _fingerprint(path) == before
    con = sqlite3.connect(path)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "delete"   # not switched to WAL
    con.close()
    with ResultStore(path, readonly=True) as store:
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            store.begin_run(store.scopes()[0]["scope"], {})


def test_a_new_store_is_marked_ours_and_an_older_unmarked_one_is_still_read(tmp_path, capsys):
    path = _good_store(tmp_path, capsys)
    con = sqlite3.connect(path)
    assert con.execute("PRAGMA application_id").fetchone()[0] == APPLICATION_ID
    con.execute("PRAGMA application_id=0")           # as stores made before #20
    con.commit()
    con.close()
    assert main(["search", "report", "--store", str(path)]) == 0
    assert main(["search", *SEARCH, "--store", str(path)]) == 0     # resumes: all done


def test_a_missing_store_folder_is_one_line(tmp_path, capsys):
    code = main(["search", *SEARCH, "--store", str(tmp_path / "no" / "r.sqlite")])
    err = capsys.readouterr().err
    assert code in (1, 2) and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "no").exists()


def test_a_second_search_on_a_store_in_use_is_refused_naming_the_first(tmp_path, capsys):
    path = tmp_path / "busy.sqlite"
    holder = subprocess.Popen(
        [sys.executable, "-c",
         "import sys, time\n"
         "from synth.search.store import StoreLock\n"
         f"lock = StoreLock({str(path)!r}).acquire()\n"
         "print('held', flush=True)\n"
         "time.sleep(120)\n"],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        started = time.monotonic()
        code = main(["search", *SEARCH, "--store", str(path)])
        err = capsys.readouterr().err
        assert code == 1, err
        assert f"pid {holder.pid}" in err and "in use" in err and "Traceback" not in err
        assert time.monotonic() - started < 10            # refused up front, not after work
        assert not path.exists()                            # nothing created for the refused run
    finally:
        holder.kill()
        holder.wait()
    # the kernel released the dead holder's lock: the stale file does not block
    assert main(["search", *SEARCH, "--store", str(path)]) == 0
    assert not Path(str(path) + ".lock").exists()


def test_store_lock_in_one_process():
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        store = Path(d) / "x.sqlite"
        with StoreLock(store):
            with pytest.raises(StoreInUseError, match=f"pid {os.getpid()}"):
                StoreLock(store).acquire()
        with StoreLock(store):               # released: can be taken again
            pass
        assert not (Path(d) / "x.sqlite.lock").exists()


def test_store_error_for_a_foreign_file_in_process(tmp_path, capsys):
    path = _foreign(tmp_path, capsys)
    with pytest.raises(StoreError, match="not a synth result store"):
        ResultStore(path)
    with pytest.raises(StoreError, match="not a synth result store"):
        ResultStore(path, readonly=True)
