"""``--plant`` takes a parameter-set name or JSON file, and what ``synth plant export``
writes."""

import json

import numpy as np
import pytest

from synth.calibration import parameter_set as ps
from synth.design import plant_source
from synth.design.plant_source import PlantNotAvailableError, load_plant
from synth.lti import FrequencyResponseSet, ModelGrid
from synth.plant.export import export_grid
from synth.plant.synthetic import synthetic_grid


def test_the_calibrated_parameter_set_by_name_is_the_shipped_plant():
    grid, fr = load_plant("gsxr1000")
    shipped = ModelGrid.load(ps.data_file("plant_gsxr1000.npz"))
    assert grid.version == shipped.version and len(grid) == 560
    assert np.array_equal(grid.A, shipped.A) and len(fr) == 560


@pytest.mark.parametrize("name", ["gsxr1000_v2", "gsxr1000_v1"])
def test_an_earlier_plant_by_name_is_its_shipped_grid_not_a_rebuild(name, monkeypatch):
    # only the default grid was looked up: an earlier version's name rebuilt Ω (18 s+)
    def no_build(*args, **kwargs):
        raise AssertionError("the plant engine was asked to build a shipped plant")

    monkeypatch.setattr(plant_source, "build_grid", no_build)
    grid, fr = load_plant(name)
    shipped = ModelGrid.load(ps.data_file(f"plant_{name}.npz"))
    assert grid.version == shipped.version != ModelGrid.load(ps.data_file("plant_gsxr1000.npz")).version
    assert np.array_equal(grid.A, shipped.A) and len(fr) == 560


@pytest.mark.slow        # a fresh cache derives the kinematics code first (~30 s)
def test_an_edited_parameter_file_is_built_by_the_engine_and_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("SYNTH_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(plant_source, "PAPER_ROLLS_DEG", (0.0, 30.0))     # 2 trims: fast
    monkeypatch.setattr(plant_source, "PAPER_SPEEDS", (20.0,))
    layout = ps.load_layout()
    layout["compliances"]["frame_twist_stiffness_Nm_per_rad"] *= 1.2
    path = tmp_path / "stiffer.json"
    path.write_text(json.dumps(layout))
    grid, fr = load_plant(str(path))
    shipped = ModelGrid.load(ps.data_file("plant_gsxr1000.npz"))
    assert len(grid) == 2 and grid.version != shipped.version
    assert list(grid.roll_deg) == [0.0, 30.0] and fr.G.shape == (2, 100)
    cached = list((tmp_path / "cache" / "plant").rglob("grid-*.npz"))
    assert len(cached) == 1                                   # the engine's cache entry
    again, _ = load_plant(str(path))
    assert np.array_equal(again.A, grid.A)


def test_an_unknown_plant_names_every_accepted_form():
    with pytest.raises(PlantNotAvailableError, match="parameter-set name"):
        load_plant("no_such_machine")
    with pytest.raises(PlantNotAvailableError, match="parameter .json"):
        load_plant("/nonexistent/params.json")


def test_plant_export_writes_what_plant_reads(tmp_path):
    grid = synthetic_grid()
    path = tmp_path / "exported.npz"
    export_grid(grid, path)
    loaded, fr = load_plant(str(path))
    assert loaded.version == grid.version and np.array_equal(loaded.A, grid.A)
    with np.load(path) as z:                         # the export's own responses are used
        assert np.array_equal(fr.G, z["G_design"])
    direct = FrequencyResponseSet.from_grid(grid)
    assert np.allclose(fr.G, direct.G, rtol=1e-10, atol=0)
