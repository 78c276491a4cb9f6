"""Realization speed: Bott–Duffin (classic and RPFG) on biquadratics, catalogue search up
to 6 elements (exact and cancelling candidates)."""

from __future__ import annotations

import time

import numpy as np

from benchmarks.timing import measure, row
from synth.errors import SynthError
from synth.networks import HAND_DESIGNS, Biquadratic, named_network
from synth.realize import realize
from synth.realize.catalogue import catalogue, generic_support, support


def _random_pr_biquadratics(count: int, seed: int = 0) -> list[Biquadratic]:
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        k, w1 = 10 ** rng.uniform(-1, 3), 10 ** rng.uniform(0, 2)
        w2 = w1 * 10 ** rng.uniform(-0.7, 0.7)
        z1, z2 = 10 ** rng.uniform(-2, 0.3, size=2)
        bq = Biquadratic.from_natural(k, w1, w2, z1, z2)
        if bq.pr_margin() > 0:
            out.append(bq)
    return out


#: A biquadratic minimum function with ω2/ω1 = 3: no network of ≤ 6 elements realises it
#: (tests/realize/test_catalogue.py), so the search visits every candidate.  (The textbook
#: (s²+s+1)/(s²+s+4), ω2/ω1 = 2, is realised by a cancelling 5-element bridge.)
GENERIC_MINIMUM = ([1.0, 0.8, 1.0], [1.0, 5.0, 9.0])


def _worst_case_minimum_search() -> None:
    try:
        catalogue(*GENERIC_MINIMUM, max_elements=6)
    except SynthError:
        pass  # expected: this minimum function needs seven elements (the RPFG bridge)
    else:
        raise AssertionError("the ω2/ω1 = 3 minimum biquadratic was fitted by ≤ 6 elements")


def _supports(networks, fast: bool) -> list[tuple]:
    rng = np.random.default_rng(0)
    if fast:
        return [generic_support(n, rng) for n in networks]
    out = []  # what a user would write: the network algebra's own admittance per network
    for n in networks:
        num, den = n.admittance(np.exp(rng.uniform(-0.5, 0.5, n.element_count)), reduce=True)
        out.append(support(num, den))
    return out


def run(quick: bool) -> list[dict]:
    rows = []
    biquads = _random_pr_biquadratics(20 if quick else 100)
    realize(biquads[0].numerator, biquads[0].denominator, method="bott-duffin")  # imports
    times = []
    for bq in biquads:
        t0 = time.perf_counter()
        r = realize(bq.numerator, bq.denominator, method="bott-duffin")
        times.append(time.perf_counter() - t0)
        assert r.verification_error < 1e-8
    times.sort()
    median = float(np.median(times))
    spread = float(np.percentile(times, 75) - np.percentile(times, 25))
    rows.append(row(f"Bott–Duffin realise + verify, random PR biquadratic (median of {len(times)})",
                    median, spread, len(times), "≤ 50 ms per biquadratic (and worst ≤ 50 ms)",
                    times[-1] <= 0.05, None, worst_s=times[-1]))
    times = []
    for bq in biquads:
        t0 = time.perf_counter()
        r = realize(bq.numerator, bq.denominator, method="bott-duffin-rpfg")
        times.append(time.perf_counter() - t0)
        assert r.verification_error < 1e-8
    times.sort()
    rows.append(row(f"Bott–Duffin–RPFG realise + verify, random PR biquadratic (median of "
                    f"{len(times)})", float(np.median(times)),
                    float(np.percentile(times, 75) - np.percentile(times, 25)), len(times),
                    "≤ 50 ms per biquadratic (and worst ≤ 50 ms)", times[-1] <= 0.05, None,
                    worst_s=times[-1]))

    net = named_network("SC-4")
    num, den = net.admittance(HAND_DESIGNS["SC-4"])
    m, sp = measure(lambda: realize(num, den, method="catalogue"), repeats=3 if quick else 7)
    rows.append(row("catalogue: SC-4 notch admittance back to s(c1,p(c2,k,b))", m, sp,
                    3 if quick else 7, "≤ 1 s", m <= 1.0))

    import topologies

    networks = list(topologies.iter_networks(5, series_parallel_only=False))
    assert _supports(networks, True) == _supports(networks, False)
    m, sp = measure(lambda: _supports(networks, True), repeats=3, warmup=0)
    base, _ = measure(lambda: _supports(networks, False), repeats=1, warmup=0)
    rows.append(row(f"catalogue filter: generic coefficient supports of all {len(networks)} "
                    "networks ≤ 5 elements", m, sp, 3, "≥ 3× faster than Network.admittance",
                    base / m >= 3, base))

    repeats = 1 if quick else 3
    cpu0 = time.process_time()
    m, sp = measure(_worst_case_minimum_search, repeats=repeats, warmup=0)
    # CPU time too: on the shared 2-core machine the wall clock is inflated by other jobs.
    cpu = (time.process_time() - cpu0) / repeats
    rows.append(row("catalogue: exhaustive search of all 4427 networks ≤ 6 elements, exact and "
                    "cancelling candidates (ω2/ω1 = 3 minimum biquadratic, none fits)", m, sp,
                    repeats, "≤ 30 s (CPU time; wall clock also reported)", cpu <= 30.0,
                    cpu_s=cpu))
    return rows
