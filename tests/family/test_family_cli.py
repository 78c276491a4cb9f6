"""``synth optimize --plant-family``: the per-variant report and clear errors."""

import json

import pytest

from synth.cli import main

from family_fixtures import synthetic_family


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_optimize_over_a_family_reports_every_variant_and_the_worst(capsys, monkeypatch):
    import synth.family.problem as fp
    monkeypatch.setattr(fp, "load_plant_family", lambda path, workers=2: synthetic_family())
    code, out, _ = run(capsys, "optimize", "SC-1", "--criterion", "Jf", "--plant-family", "x",
                       "--random", "0", "--json")
    data = json.loads(out)
    assert code == 0
    fam = data["family"]
    assert [r["variant"] for r in fam["variants"]] == ["nominal", "soft frame", "stiff steer", "slow tyre"]
    assert fam["inadmissible"] == [] and fam["models"] == 36
    worst = max(fam["variants"], key=lambda r: r["J"])
    assert fam["worst_variant"] == worst["variant"] and fam["J"] == pytest.approx(worst["J"])
    assert data["J"] == pytest.approx(fam["J"])
    code, out, _ = run(capsys, "optimize", "SC-1", "--plant-family", "x", "--random", "0")
    assert code == 0 and "worst variant" in out and "slow tyre" in out


def test_a_bad_family_file_or_two_plants_end_in_one_line(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[parameter]]\npath = "masses_kg.nobody"\nrange = [1.0, 2.0]\nreason = "x"\n')
    code, _, err = run(capsys, "optimize", "SC-1", "--plant-family", str(bad))
    assert code == 2 and "unknown parameter path" in err and len(err.strip().splitlines()) == 1
    code, _, err = run(capsys, "optimize", "SC-1", "--plant-family", str(bad), "--plant", "synthetic")
    assert code == 2 and "not both" in err


def test_evaluate_over_a_family_reports_every_variant(capsys, monkeypatch):
    import synth.family.problem as fp
    monkeypatch.setattr(fp, "load_plant_family", lambda path, workers=2: synthetic_family())
    code, out, _ = run(capsys, "evaluate", "SC-1", "--params", "c=6.944", "--criterion", "Jf",
                       "--plant-family", "x", "--json")
    data = json.loads(out)
    assert code == 0 and len(data["variants"]) == 4 and data["models"] == 36
    assert data["J"] == pytest.approx(max(r["J"] for r in data["variants"]))


def test_plant_family_writes_a_union_that_plant_reads(capsys, monkeypatch, tmp_path):
    import synth.family.problem as fp
    monkeypatch.setattr(fp, "load_plant_family", lambda path, workers=2: synthetic_family())
    out_path = tmp_path / "union.npz"
    code, out, _ = run(capsys, "plant", "family", "-o", str(out_path), "--json")
    assert code == 0 and json.loads(out)["models"] == 36
    code, out, _ = run(capsys, "evaluate", "SC-1", "--params", "c=6.944", "--criterion", "Jf",
                       "--plant", str(out_path), "--json")
    direct = synthetic_family().report({"c": 6.944}, "SC-1", "Jf")
    assert code == 0 and json.loads(out)["J"] == pytest.approx(direct["J"], rel=1e-12)


def test_convex_over_a_family_reports_every_variant(capsys, monkeypatch):
    import synth.family.problem as fp
    monkeypatch.setattr(fp, "load_plant_family", lambda path, workers=2: synthetic_family())
    code, out, _ = run(capsys, "optimize", "SC-2", "--method", "convex", "--plant-family", "x",
                       "--sqp-start", "none", "--json")
    data = json.loads(out)
    assert code == 0 and data["method"] == "convex" and data["family"]["inadmissible"] == []
    assert data["J"] == pytest.approx(data["family"]["J"], rel=1e-9)
