"""A small family of synthetic machines (the test fixture plant, not the motorcycle)."""

from synth.family.problem import problem_from_grids
from synth.family.spec import Machine
from synth.lti import FrequencyResponseSet
from synth.plant.synthetic import SyntheticParameters, synthetic_grid

ROLLS, SPEEDS = (0, 30, 45), (10, 40, 70)


def synthetic_family():
    variants = {"nominal": SyntheticParameters(),
                "soft frame": SyntheticParameters(frame_damping_ref=40.0),
                "stiff steer": SyntheticParameters(steer_stiffness=900.0, steer_inertia=0.33),
                "slow tyre": SyntheticParameters(relaxation_length=0.13)}
    grids = [synthetic_grid(ROLLS, SPEEDS, params=p) for p in variants.values()]
    responses = [FrequencyResponseSet.from_grid(g) for g in grids]
    return problem_from_grids(grids, [Machine(n, {}) for n in variants], responses=responses)

