"""Every shipped data file is in the package data, so a wheel install has it too."""

import fnmatch
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("package", ["synth", "topologies"])
def test_every_data_file_is_package_data(package):
    # the default machine family (synth/data/family_gsxr1000.toml) was missing: editable
    # installs found it, a wheel would not have
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = config["tool"]["setuptools"]["package-data"][package]
    data = ROOT / package / "data"
    files = [p.relative_to(ROOT / package).as_posix() for p in data.iterdir() if p.is_file()]
    assert files
    missing = [f for f in files if not any(fnmatch.fnmatch(f, pat) for pat in patterns)]
    assert not missing, f"not in [tool.setuptools.package-data].{package}: {missing}"
