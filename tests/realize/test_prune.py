"""Elements of near-degenerate value are pruned when the match does not change."""

import numpy as np

from synth.realize import prepare, realize
from synth.realize.pipeline import _realize_one
from synth.realize.prune import prune
from synth.realize.result import verify

# The degree-3 J_f optimum of the shipped plant (paper, quick mode): a denominator root at
# -1.07e-8 rad/s next to a pole at 0 makes Bott–Duffin extract a 1.9e130 N·m·s/rad damper
# and a 1.6e20 N·m/rad spring (rigid links), which used to be returned as they were.
NUM = [12.396537167758343, 555.3621572111791, 12634.687775716873, 343138.2598335366]
DEN = [1.0, 26.510028315476543, 826.0471360944941, 8.865283987175432e-06]


def test_rigid_link_elements_of_a_near_degenerate_target_are_pruned():
    r = prune(_realize_one("bott-duffin", *prepare(NUM, DEN)))
    assert r.element_count == 10                     # 12 before pruning
    assert max(r.values.values()) < 1e20
    assert any("pruned 2 element(s)" in n for n in r.notes)
    assert verify(r.network, r.values, np.array(NUM), np.array(DEN)) <= 1e-8


def test_realize_prunes_then_merges_the_parallel_inerters():
    # Pruning leaves p(c1,b3,b2,b1); merging makes the three inerters one: 12 → 10 → 8.
    r = realize(NUM, DEN, "bott-duffin")
    assert r.element_count == 8 and r.target_realised == "exact"
    assert any("pruned 2 element(s)" in n for n in r.notes)
    assert any("p(b3,b2,b1) → b3" in n for n in r.notes)
    assert verify(r.network, r.values, np.array(NUM), np.array(DEN)) <= 1e-8


def test_nothing_is_pruned_from_a_minimal_realisation():
    r = realize([1.0, 1.0, 1.0], [1.0, 1.0, 4.0], "bott-duffin")
    assert r.element_count == 8 and not any("pruned" in n for n in r.notes)
