"""The old British module path and class names stay importable (docs/architecture.md,
"Spelling"): the same objects as the American ones, not copies."""

import ast
from pathlib import Path

import synth.design.parameterisation as old
import synth.design.parameterization as new


def test_old_names_are_the_new_objects():
    assert old.Parameterisation is new.Parameterization
    assert old.NetworkParameterisation is new.NetworkParameterization
    assert old.BiquadraticParameterisation is new.BiquadraticParameterization
    assert old.design_target is new.design_target and old.admittance_of is new.admittance_of
    target = old.design_target("SC-5")
    assert isinstance(target, old.BiquadraticParameterisation)


def test_the_shim_exports_every_public_name_of_the_module():
    tree = ast.parse(Path(new.__file__).read_text(encoding="utf-8"))
    defined = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    defined |= {t.id for n in tree.body if isinstance(n, (ast.Assign, ast.AnnAssign))
                for t in (n.targets if isinstance(n, ast.Assign) else [n.target])
                if isinstance(t, ast.Name)}
    public = {n for n in defined if not n.startswith("_")}
    assert public and public <= set(old.__all__)
    for name in old.__all__:
        assert getattr(old, name) is getattr(new, name.replace("Parameterisation",
                                                               "Parameterization"))
