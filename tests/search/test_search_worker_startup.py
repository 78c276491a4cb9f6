"""Pool workers import this package, not a folder named ``synth`` in the current directory
(#20: Python 3.11's fork server put the current folder first on its path)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import synth

ROOT = Path(synth.__file__).resolve().parent.parent


def test_search_started_beside_a_folder_named_synth(tmp_path):
    decoy = tmp_path / "project"
    (decoy / "synth").mkdir(parents=True)     # another project's package named synth
    (decoy / "synth" / "__init__.py").write_text("")
    entry = tmp_path / "bin" / "synth_entry.py"       # as the console script: its own folder first
    entry.parent.mkdir()
    entry.write_text("import sys\nfrom synth.cli import main\n"
                     "if __name__ == '__main__':\n    sys.exit(main())\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "SYNTH_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("PYTHONSAFEPATH", None)
    proc = subprocess.run(
        [sys.executable, str(entry), "search", "--max-elements", "1", "--kinds", "c",
         "--plant", "synthetic:small", "--store", str(tmp_path / "r.sqlite"), "--engine", "local",
         "--jobs", "1", "--no-progress", "--no-references", "--starts", "1", "--max-iter", "3"],
        cwd=decoy, env=env, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "J = " in proc.stdout


def test_worker_path_env_puts_the_package_first():
    from synth.search.engines import worker_path_env

    env = worker_path_env()
    assert env["PYTHONSAFEPATH"] == "1"
    if "PYTHONPATH" in env:
        assert env["PYTHONPATH"].split(os.pathsep)[0] == str(ROOT)
