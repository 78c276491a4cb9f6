"""A network searched by its string starts where the study's network of the same
structure starts (the search's ``s(k,c,b)`` took the generic start and ended at J_f
106.8 on plant v3, against SQP's 39.67 from SC-2's start)."""

import pytest

from synth.design.parameterization import design_target, hand_start


@pytest.mark.parametrize("name, text", [("SC-1", "c"), ("SC-2", "s(k,c,b)"), ("SC-2", "s(b,c,k)"),
                                        ("SC-3", "s(b,p(k,c))"), ("SC-3", "s(p(c,k),b)"),
                                        ("SC-4", "s(c1,p(c2,k,b))")])
def test_a_study_structure_by_its_string_takes_the_study_start(name, text):
    assert hand_start(design_target(text)) == hand_start(design_target(name))


def test_other_networks_keep_the_generic_start():
    label, params = hand_start(design_target("p(k,c,b)"))
    assert label == "generic" and set(params) == {"k", "c", "b"}
