"""The motorcycle model engine: parameters, nonlinear model, trims, linear models, grids.

Public API (SI units, SAE axes: x forward, y right, z down; roll and steer positive to
the right)::

    from synth.plant import Plant, paper_grid, build_grid, load_parameters
    plant = Plant("sl2001")                  # or Plant(load_parameters("sl2001", tyre="linear"))
    trim = plant.trim(roll_deg=30.0, speed=20.0)
    model = plant.linear_model(30.0, 20.0)   # synth.lti.LinearModel
    modes = plant.modes(30.0, 20.0)          # named eigenvalues
    grid = paper_grid("sl2001")              # synth.lti.ModelGrid over Ω, cached on disk

Modules: :mod:`~synth.plant.kinematics` (symbolic derivation, generated code),
:mod:`~synth.plant.params`, :mod:`~synth.plant.tyres`, :mod:`~synth.plant.model`
(Kane's equations), :mod:`~synth.plant.trim`, :mod:`~synth.plant.linear`,
:mod:`~synth.plant.modes`, :mod:`~synth.plant.engine`, :mod:`~synth.plant.whipple`,
:mod:`~synth.plant.export`.
"""

from synth.plant.engine import MODEL_VERSION, Plant, build_grid, grid_version, paper_grid
from synth.plant.linear import jacobians, linearize
from synth.plant.model import INPUT_NAMES, Motorcycle
from synth.plant.modes import Mode, classify
from synth.plant.params import MotorcycleParameters, load_parameters, resolve_parameter_file
from synth.plant.trim import Trim, TrimSolver, mirror
from synth.plant.tyres import LinearTyre, MagicFormulaMC, PenaltyTyre, TyreModel

__all__ = [
    "MODEL_VERSION", "Plant", "build_grid", "grid_version", "paper_grid", "jacobians",
    "linearize", "resolve_parameter_file",
    "INPUT_NAMES", "Motorcycle", "Mode", "classify", "MotorcycleParameters",
    "load_parameters", "Trim", "TrimSolver", "mirror", "LinearTyre", "MagicFormulaMC",
    "PenaltyTyre", "TyreModel",
]
