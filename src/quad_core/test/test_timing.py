"""Loop timing against sample sequences whose misses, lateness and jitter are known by hand."""

import numpy as np
import pytest

from quad_core.timing import WINDOW, DurationHistogram, LoopTiming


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


def test_on_the_timers_grid_a_late_sample_is_late_and_only_a_skipped_instant_is_missed():
    times = (0.0002, 0.0161, 0.0203, 0.0545, 0.0601)  # instant 1 6.1 ms late, 5 4.5 ms; 3 and 4 skipped
    timing = LoopTiming(0.01)
    timing.set_grid(0.0)
    for t in times:
        timing.sample(t)
    r = timing.report()
    assert (r['samples'], r['missed'], r['late']) == (5, 2, 1)
    assert r['missed_share'] == pytest.approx(2 / 7)
    intervals_only = LoopTiming(0.01)
    for t in times:
        intervals_only.sample(t)
    assert intervals_only.skipped == 3  # the late sample's 1.59-period interval counts as a skip


def test_on_the_grid_a_sample_caught_up_after_a_period_is_not_missed():
    timing = LoopTiming(0.01)
    timing.set_grid(0.05)  # any instant of the grid
    for t in (0.0001, 0.0103, 0.0312, 0.0315, 0.0401):  # instant 2 taken after instant 3 began
        timing.sample(t)
    assert timing.skipped == 0 and timing.late == 1  # both in instant 3's slot: the first was late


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


def test_duration_percentiles_match_the_exact_ones_within_the_bin_width():
    rng = np.random.default_rng(3)
    durations = rng.lognormal(np.log(2e-4), 0.8, 20000)
    hist = DurationHistogram()
    for d in durations:
        hist.add(float(d))
    for q in (1, 50, 90, 99, 99.9):
        assert hist.percentile(q) == pytest.approx(np.percentile(durations, q), rel=1.5 * DurationHistogram.RESOLUTION)
    assert (hist.minimum, hist.maximum, hist.count) == (durations.min(), durations.max(), len(durations))
    assert hist.mean == pytest.approx(durations.mean(), rel=1e-12)


def test_a_duration_histogram_costs_the_same_memory_for_any_flight_length():
    hist = DurationHistogram()
    size = hist._counts.nbytes
    for d in np.linspace(-1e-3, 2e3, 100000):
        hist.add(float(d))
    hist.add(float('nan'))
    assert hist._counts.nbytes == size and hist.count == 100000
    assert hist.percentile(0) == -1e-3 and hist.percentile(100) == 2e3


def test_an_empty_histogram_has_no_percentile():
    assert DurationHistogram().percentile(50) is None


@pytest.mark.parametrize('on_grid', [False, True])
def test_a_pause_with_resume_misses_nothing_and_without_it_every_paused_instant_is_missed(on_grid):
    def flown(resume: bool) -> LoopTiming:
        timing = LoopTiming(0.01)
        if on_grid:
            timing.set_grid(0.0)
        for k in range(10):
            timing.sample(k * 0.01)
        timing.sample(0.12)  # instants 10 and 11 skipped before the pause
        if resume:
            timing.resume(0.495)  # 36 instants paused (13 to 48), then the next one is 0.50
        for k in range(50, 60):
            timing.sample(k * 0.01)
        return timing

    paused = flown(resume=True)
    assert (paused.samples, paused.skipped, paused.late) == (21, 2, 0)
    assert paused.report()['max_interval_s'] == pytest.approx(0.03)  # 0.09 to 0.12; the pause is none
    unpaused = flown(resume=False)
    assert unpaused.skipped == 2 + 37 and unpaused.max_interval == pytest.approx(0.38)
