"""The shipped ≤ 6 families artefact against fresh computations, and the work budgets.

Fast: the artefact is current, small, used for covered requests only, and its ≤ 5 part
(and ≤ 3, ≤ 4: the replayed streaming order) equals a fresh grouping exactly.  Slow: a
seeded sample of 6-element signature buckets is regrouped from scratch.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from synth.networks import parse
import topologies
from topologies import artefact, families
from topologies.families import STATS, _Map, _TooLarge, _Work, group_families
from topologies.filters import Filters

#: 6-element signature buckets regrouped by the slow test (seeded choice).
SAMPLE_BUCKETS, SAMPLE_SEED = 3, 2026


@pytest.fixture(scope="module")
def document():
    doc = artefact._document(artefact.ARTEFACT_PATH, artefact.grouping_version())
    assert doc is not None, ("the families artefact is missing or stale: regenerate it with "
                             "`python -m synth.cli._artefact --write`")
    return doc


def test_artefact_is_current_and_small(document):
    assert document["max_elements"] == 6
    assert len(document["networks"]) == sum(topologies.count_networks(6).values()) == 2753
    assert artefact.ARTEFACT_PATH.stat().st_size < 256 * 1024
    members = sorted(t for f in document["families"] for t in f["members"])
    assert members == sorted(e[0] for e in document["networks"])          # a partition


def test_five_element_part_equals_a_fresh_grouping(document):
    before = STATS["work_exhausted"]
    fresh = list(topologies.iter_families(5, cached=False))
    # No elimination hits the work budget at ≤ 5 elements: these are exactly the
    # families of the unbounded elimination (384, as before the budgets).
    assert STATS["work_exhausted"] == before
    assert len(fresh) == 384
    stored = artefact.stored_families(Filters.make(5))
    assert stored == fresh                        # same Family objects, same order


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_smaller_requests_replay_the_streaming_order(document, n):
    assert artefact.stored_families(Filters.make(n)) == list(topologies.iter_families(n, cached=False))


def test_iter_families_reads_covered_requests_only(document, monkeypatch):
    fams = list(topologies.iter_families(6))
    assert len(fams) == len(document["families"])
    assert [f.key for f in fams] == [f["key"] for f in document["families"]]
    assert sum(f.size for f in fams) == 2753
    # Not covered: other filters, or more elements, are computed (the loader says None).
    assert artefact.stored_families(Filters.make(4, kinds="kc")) is None
    assert artefact.stored_families(Filters.make(4, max_reactive=2)) is None
    assert artefact.stored_families(Filters.make(7)) is None
    assert artefact.covers(Filters.make(5, max_per_kind={"c": 5}))       # same filter
    called = []
    monkeypatch.setattr(topologies.api, "stored_families", lambda f: called.append(f))
    list(topologies.iter_families(2))
    assert called                                 # covered requests go to the artefact
    called.clear()
    assert len(list(topologies.iter_families(2, cached=False))) == 9 and not called


def test_a_changed_enumeration_is_refused(document):
    nets = list(topologies.iter_networks(3))
    nets[5] = parse("s(k,c)")
    with pytest.raises(artefact.ArtefactError, match="network 5"):
        artefact.stored_families(Filters.make(3), networks=nets)


def test_stale_or_missing_artefact_falls_back(tmp_path: Path):
    assert artefact.stored_families(Filters.make(3), path=tmp_path / "none.json.gz") is None
    small = tmp_path / "f3.json.gz"
    artefact.write(small, 3)
    assert artefact.stored_families(Filters.make(3), path=small) == list(
        topologies.iter_families(3, cached=False))
    assert artefact.stored_families(Filters.make(4), path=small) is None    # not covered
    assert small.read_bytes() == (artefact.write(tmp_path / "g.json.gz", 3) and
                                  (tmp_path / "g.json.gz").read_bytes())     # deterministic


def test_work_budget_stops_a_product_before_computing_it():
    ring = _Map(parse("s(k,c,b)")).ring
    x, y = ring.gens[:2]
    work = _Work(steps=5, products=3)
    assert work.mul(x + y, x) == x * x + x * y and work.products == 1
    with pytest.raises(_TooLarge):
        work.mul(x + y, x + y)                    # 4 term products > 1 left
    assert work.products == 1                     # refused, not charged


def test_a_hard_elimination_is_bounded(monkeypatch):
    # This network has no rational inverse; its failing elimination computed 6.9 million
    # term products (8-78 s CPU) before the budget.  It now stops within the budget.
    net = parse("s(c1,p(c2,s(b1,p(k,s(c3,b2)))))")
    monkeypatch.setattr(families, "ELIMINATION_PRODUCTS", 50_000)
    m = _Map(net)
    before = STATS["work_exhausted"]
    assert families._inverse(m)[1] == []
    assert STATS["work_exhausted"] == before + 1
    assert 0 <= m.work_left.products < 50_000    # the overrunning product was not computed


@pytest.mark.slow
def test_sampled_six_element_buckets_regrouped_from_scratch(document):
    entries = document["networks"]
    six = sorted({sig for text, sig, _ in entries if parse(text).element_count == 6})
    chosen = random.Random(SAMPLE_SEED).sample(six, SAMPLE_BUCKETS)
    nets = list(topologies.iter_networks(6))
    for sig in chosen:
        bucket = [net for net, e in zip(nets, entries) if e[1] == sig]
        stored_sig = tuple(artefact._tuple(s) for s in document["signatures"][sig])
        assert all(_Map(net).signature == stored_sig for net in bucket)
        fresh = sorted(sorted(str(m) for m in f.members) for f in group_families(bucket))
        stored = sorted(sorted(f["members"]) for f in document["families"] if f["signature"] == sig)
        assert fresh == stored, sig


def test_reduction_by_division_is_the_field_quotient():
    # _reduced's shortcut (exact division after splitting monomials and contents) must
    # give the same element of Q(x) as sympy's gcd-based quotient, also when it does not
    # apply (no division) — a wrong shortcut would corrupt every later certificate.
    from sympy import ZZ
    from sympy.polys.fields import field
    K, x, y, z = field("x,y,z", ZZ)
    R = K.ring
    X, Y, Z = R.gens
    g = X * Y + 2 * Z ** 2 + 3 * X + 1
    cases = [(6 * X * g, 4 * Y * Z * g * (X + Z)),          # numerator divides, up to 3X/2YZ
             (10 * Z * g * (X + Y + 1), 4 * X * Z * g),     # denominator divides
             (X * g + Y, Z * g + 1),                          # neither: falls back to the gcd
             (2 * X + 4 * Y, 6 * Z + 2)]
    for cn, cd in cases:
        assert families._reduced(cn, cd, K) == K(cn) / K(cd)
