"""Export of a plant grid to one ``.npz`` file.

Schema (every array has the model axis first, models in speed-major order):

=================  =====================  ==========================================
key                shape                  meaning (units)
=================  =====================  ==========================================
A, B, C, D         (n, nx, nx) …          state space per trim (SI; see synth.lti)
roll_deg, speed    (n,)                   trim roll angle (deg), speed (m/s)
wheelbase          (n,)                   contact-point distance at the trim (m)
states, inputs,    (nx,), (3,), (ny,)     names (str); input 0 steer torque N·m,
outputs                                   1/2 road displacement front/rear m
omega_design       (100,)                 design frequencies (rad/s)
G_design           (n, 100) complex       δ/T (rad/(N·m))
P11_design         (n, 100) complex       δ/d with wheelbase filtering (rad/m)
P_front_design,    (n, 100) complex       δ/d_front, δ/d_rear (rad/m)
P_rear_design
omega_plot         (400,)                 dense plotting grid, 10^0 … 10^2.5 rad/s
G_plot, P11_plot   (n, 400) complex       as above on the plotting grid
version            ()                     plant version key (model + parameters)
meta               ()                     JSON {version, states, outputs}: the
                                          ``ModelGrid.save`` key, so ``ModelGrid.load``
                                          and ``--plant FILE`` read this file
schema             ()                     this table as text
=================  =====================  ==========================================
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from synth.lti import INPUTS, FrequencyResponseSet, ModelGrid, design_frequencies

PLOT_FREQUENCIES = np.logspace(0.0, 2.5, 400)


def export_grid(grid: ModelGrid, path: str | Path) -> dict:
    """Write ``grid`` and its frequency responses to ``path`` (npz); returns a summary."""
    design = FrequencyResponseSet.from_grid(grid, design_frequencies())
    plot = FrequencyResponseSet.from_grid(grid, PLOT_FREQUENCIES)
    np.savez_compressed(
        path, A=grid.A, B=grid.B, C=grid.C, D=grid.D, roll_deg=grid.roll_deg, speed=grid.speed,
        wheelbase=grid.wheelbase, states=np.array(grid.states), inputs=np.array(INPUTS),
        outputs=np.array(grid.outputs), omega_design=design.omega, G_design=design.G,
        P11_design=design.P11, P_front_design=design.P_front, P_rear_design=design.P_rear,
        omega_plot=plot.omega, G_plot=plot.G, P11_plot=plot.P11, version=np.array(grid.version),
        meta=np.array(json.dumps({"version": grid.version, "states": list(grid.states),
                                  "outputs": list(grid.outputs)})),
        schema=np.array(__doc__),
    )
    return {"path": str(path), "models": len(grid), "states": grid.state_count,
            "version": grid.version}
