"""Options several commands share."""

from __future__ import annotations

import argparse

__all__ = ["add_plant_argument"]


def add_plant_argument(parser: argparse.ArgumentParser) -> None:
    """``--plant``: which plant a design command loads (see
    :func:`synth.design.plant_source.load_plant`)."""
    parser.add_argument(
        "--plant", default=None, metavar="PLANT",
        help="'synthetic' (test plant on the 560-trim grid), 'synthetic:small' (4x4 grid), or a "
             "ModelGrid .npz path; default: the shipped calibrated GSX-R1000 plant "
             "(synth/data/plant_gsxr1000.npz)")
