"""``synth optimize --plant-family``: the per-variant report and clear errors."""

import json

import numpy as np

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


def test_search_over_a_family_names_each_winners_worst_variant(capsys, monkeypatch, tmp_path):
    """``synth search --plant-family``: the search runs on the union of the variants, and
    each winner is judged on every machine; the worst variant is the one where its J is
    largest, equal to the union's J (checked against a fresh evaluation per variant)."""
    import synth.family.problem as fp
    from synth.design.criteria import evaluate_network
    from synth.networks import parse

    fam = synthetic_family()
    monkeypatch.setattr(fp, "load_plant_family", lambda path, workers=2: fam)
    code, out, err = run(capsys, "search", "--max-elements", "1", "--plant-family", "x",
                         "--store", str(tmp_path / "s.sqlite"), "--starts", "0",
                         "--max-iter", "20", "--engine", "serial", "--no-references",
                         "--no-progress", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["best"], "no stable design found"
    for row in data["best"]:
        report = row["family"]
        per_variant = {r["variant"]: r["J"] for r in report["variants"]}
        assert report["worst_variant"] == max(per_variant, key=per_variant.get)
        assert max(per_variant.values()) == pytest.approx(row["J"], rel=1e-9)
        name, index = report["worst_variant"], [m.name for m in fam.machines].index(
            report["worst_variant"])
        sub = fam.problem.subset(np.flatnonzero(fam.variant == index))
        again = evaluate_network(parse(row["network"]), row["params"], sub, criterion="Jf")
        assert again.J == pytest.approx(per_variant[name], rel=1e-9)
    code, out, _ = run(capsys, "search", "--max-elements", "1", "--plant-family", "x",
                       "--plant", "synthetic", "--store", str(tmp_path / "t.sqlite"))
    assert code == 2


def test_bound_over_a_family_reports_the_worst_variant(capsys, monkeypatch):
    import synth.family.problem as fp
    monkeypatch.setattr(fp, "load_plant_family", lambda path, workers=2: synthetic_family())
    code, out, err = run(capsys, "bound", "--order", "1", "--quick", "--plant-family", "x",
                         "--json")
    assert code == 0, err
    data = json.loads(out)
    per_variant = {r["variant"]: r["J"] for r in data["family"]["variants"]}
    assert data["family"]["worst_variant"] == max(per_variant, key=per_variant.get)
    assert max(per_variant.values()) == pytest.approx(data["J"], rel=1e-6)
    code, out, _ = run(capsys, "bound", "--order", "1", "--quick", "--plant-family", "x")
    assert code == 0 and "worst variant" in out
