"""Loop timing against sample sequences whose misses, lateness and jitter are known by hand."""

import numpy as np
import pytest

from quad_core.timing import WINDOW, LoopTiming


def test_a_regular_loop_misses_nothing():
    timing = LoopTiming(0.01)
    for k in range(1000):
        timing.sample(5.0 + k * 0.01)
    r = timing.report()
    assert (r['samples'], r['missed'], r['late'], r['missed_share']) == (1000, 0, 0, 0.0)
    assert r['jitter_p99_s'] < 1e-9


def test_gaps_count_the_instants_skipped():
    timing = LoopTiming(0.01)
    times = [0.00, 0.01, 0.04, 0.05, 0.10, 0.11]  # 2 skipped after 0.01, 4 after 0.05
    for t in times:
        timing.sample(t)
    assert timing.skipped == 6 and timing.samples == 6
    assert timing.missed_share == pytest.approx(6 / 12)


def test_a_sample_more_than_a_tenth_of_a_period_after_its_instant_is_late():
    timing = LoopTiming(0.01)
    for t in (0.0, 0.0161, 0.0261):  # 1.61 periods rounds to a skipped instant, not a late one
        timing.sample(t)
    assert timing.late == 0 and timing.skipped == 1
    timing = LoopTiming(0.01)
    for t in (0.0, 0.0149, 0.0249, 0.0358, 0.0476):  # 4.9 ms late, on time, 0.9 ms late, 1.8 ms late
        timing.sample(t)
    assert timing.late == 2 and timing.skipped == 0


def test_jitter_percentiles_of_a_known_distribution():
    rng = np.random.default_rng(2)
    deviations = rng.uniform(0.0, 0.002, 3000)  # intervals of 10 ms + U[0, 2] ms
    timing = LoopTiming(0.01)
    t = 0.0
    timing.sample(t)
    for d in deviations:
        t += 0.01 + d
        timing.sample(t)
    p50, p99 = timing.jitter_percentiles()
    assert p50 == pytest.approx(0.001, abs=1e-4) and p99 == pytest.approx(0.00198, abs=1e-4)


def test_memory_does_not_grow_with_the_flight():
    timing = LoopTiming(0.001)
    for k in range(3 * WINDOW):
        timing.sample(k * 0.001 + (0.0004 if k >= 2 * WINDOW else 0.0) * (k % 2))
    assert timing._jitter.size == WINDOW
    # Only the newest WINDOW intervals count: the last third alternates 0.4 ms early and late.
    assert timing.jitter_percentiles()[0] == pytest.approx(0.0004, abs=1e-9)


def test_period_must_be_positive():
    with pytest.raises(ValueError, match='positive'):
        LoopTiming(0.0)
