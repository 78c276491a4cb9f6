"""The Python API tutorial (docs/tutorial.md): its code blocks run, in order, in one
namespace, as a reader would paste them into a notebook."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

TUTORIAL = Path(__file__).resolve().parents[1] / "docs" / "tutorial.md"
BLOCK = re.compile(r"```python\n(.*?)```", re.S)


def blocks() -> list[str]:
    return BLOCK.findall(TUTORIAL.read_text())


def test_the_tutorial_has_its_six_steps():
    text = TUTORIAL.read_text()
    assert len(re.findall(r"^## \d\. ", text, re.M)) == 6
    assert len(blocks()) >= 6


@pytest.mark.slow
def test_every_tutorial_block_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for i, code in enumerate(blocks()):
        try:
            exec(compile(code, f"{TUTORIAL.name} block {i + 1}", "exec"), namespace)
        except Exception as exc:                     # name the block that failed
            raise AssertionError(f"tutorial block {i + 1} failed: {exc!r}\n{code}") from exc
    out = capsys.readouterr().out
    assert "560 trims" in out and ".SUBCKT" in out.upper()
