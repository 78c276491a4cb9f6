"""Options several commands share."""

from __future__ import annotations

import argparse

__all__ = ["add_plant_argument", "add_plant_family_argument"]


def add_plant_argument(parser: argparse.ArgumentParser) -> None:
    """``--plant``: which plant a design command loads (see
    :func:`synth.design.plant_source.load_plant`)."""
    parser.add_argument(
        "--plant", default=None, metavar="PLANT",
        help="'synthetic' (test plant on the 560-trim grid), 'synthetic:small' (4x4 grid), a "
             "ModelGrid .npz path (also a 'synth plant export' file), or a parameter set: a "
             "name (gsxr1000, gsxr1000_v2, gsxr1000_v1, sl2001) or a parameter .json file, built over the "
             "560 trims by the plant engine and cached; default: the shipped calibrated "
             "GSX-R1000 plant (synth/data/plant_gsxr1000.npz)")


def add_plant_family_argument(parser: argparse.ArgumentParser) -> None:
    """``--plant-family FILE``: design over a machine family's variants × trims (see
    :func:`synth.family.problem.load_plant_family`)."""
    parser.add_argument(
        "--plant-family", default=None, metavar="FILE",
        help="design over a machine family (TOML/JSON, schema synth.family.spec; 'default' "
             "= synth/data/family_gsxr1000.toml): the nominal machine and 8 design variants "
             "x 560 trims; reports every variant and the worst")
