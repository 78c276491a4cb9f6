"""Out-of-sample validation: reproducible with a seed, the same on every engine."""

import numpy as np
import pytest

from synth.family import load_family, sample
from synth.family.validation import Design, validate
from synth.errors import ParameterError

AXES = dict(rolls=(0.0, 45.0), speeds=(15.0,))       # 2 trims per machine: fast
DESIGNS = [Design("damper", "c", {"c": 6.944}),
           Design("SC-2", "SC-2", {"k": 426.03, "c": 12.13, "b": 0.1562})]


@pytest.fixture(scope="module")
def family():
    return load_family()


def test_out_of_sample_statistics_are_reproducible_with_a_seed(family):
    a = validate(family, DESIGNS, n=3, seed=11, engine="serial", **AXES)
    b = validate(family, DESIGNS, n=3, seed=11, engine="serial", **AXES)
    assert np.array_equal(a.J, b.J) and np.array_equal(a.stable, b.stable)
    assert a.statistics() == b.statistics()
    c = validate(family, DESIGNS, n=3, seed=12, engine="serial", **AXES)
    assert not np.array_equal(a.J, c.J)
    stats = a.statistics()["SC-2"]
    col = a.J[:, 1]
    assert stats["worst"] == col.max() and stats["median"] == np.median(col)
    assert stats["stabilised"] == np.mean(a.stable[:, 1])
    assert a.seconds.shape == (3,) and np.all(a.seconds > 0)


def test_the_local_pool_gives_the_serial_answer(family):
    a = validate(family, DESIGNS, n=2, seed=3, engine="serial", **AXES)
    b = validate(family, DESIGNS, n=2, seed=3, engine="local", workers=2, **AXES)
    assert np.array_equal(a.J, b.J) and np.array_equal(a.stable, b.stable)


def test_validation_refuses_a_design_variant_and_an_unknown_engine(family):
    from synth.family import design_variants
    with pytest.raises(ParameterError, match="design variant"):
        validate(family, DESIGNS, machines=design_variants(family)[1:2], engine="serial", **AXES)
    with pytest.raises(ParameterError, match="engine"):
        validate(family, DESIGNS, machines=sample(family, 1), engine="cluster", **AXES)


@pytest.mark.slow
def test_dask_gives_the_serial_answer(family):
    pytest.importorskip("distributed")
    a = validate(family, DESIGNS, n=2, seed=5, engine="serial", **AXES)
    b = validate(family, DESIGNS, n=2, seed=5, engine="dask", workers=2, **AXES)
    assert np.array_equal(a.J, b.J) and np.array_equal(a.stable, b.stable)


def test_pool_workers_use_the_callers_cache_folder(family, tmp_path, monkeypatch):
    """A pool's fork server keeps the environment of the moment it started: with the cache
    folder changed between two validations in one process, the second one's workers used
    the first folder (in the benchmark a deleted one, so every worker derived the
    kinematics again and 2 workers were slower than 1).  The task now carries the folder."""
    from synth.family.grids import cache_folder

    first, second = tmp_path / "first", tmp_path / "second"
    monkeypatch.setenv("SYNTH_CACHE_DIR", str(first))
    validate(family, DESIGNS, n=1, seed=5, engine="local", workers=1, **AXES)
    monkeypatch.setenv("SYNTH_CACHE_DIR", str(second))
    validate(family, DESIGNS, n=1, seed=6, engine="local", workers=1, **AXES)
    assert cache_folder().is_relative_to(second)
    assert len(list(cache_folder().glob("grid-*.npz"))) == 1     # the second machine's grid
