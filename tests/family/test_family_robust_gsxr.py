"""The default GSX-R1000 family end to end (slow: 8 cold grid builds without a cache)."""

import pytest

from synth.design.criteria import stability
from synth.design.problem import DesignProblem
from synth.design.sqp import optimize_network
from synth.family.problem import admittance_of, family_problem


@pytest.mark.slow
def test_a_robust_sc2_is_admissible_on_every_design_variant_of_the_default_family():
    fam = family_problem(None, workers=2)
    assert len(fam) == 9 * 560
    # the optimiser's default starts: on plant v3 the hand start alone ends inadmissible
    res = optimize_network("SC-2", fam.problem, None, "Jf", n_random=4, max_iter=60)
    num, den = admittance_of("SC-2", res.params)
    for build in fam.builds:            # each variant on its own, from its own grid
        own = DesignProblem(build.grid, None)
        assert stability(own, num, den).admissible, build.name
    report = fam.report(res.params, "SC-2", "Jf")
    assert report["inadmissible"] == []
    assert report["J"] == pytest.approx(max(r["J"] for r in report["variants"]), rel=1e-12)
    # the nominal-only optimum is worse over the family than the robust one
    nominal = optimize_network("SC-2", fam.variant_problem(0), None, "Jf", n_random=0, max_iter=60)
    assert fam.report(nominal.params, "SC-2", "Jf")["J"] > res.J
