"""What ./quad fly says about a flight whose loops missed samples."""

from quad_lab.cli.common import loop_text
from quad_runner.cli.fly import missed_sample_warnings


def _loop(samples, missed):
    return {'samples': samples, 'missed': missed, 'late': 3, 'missed_share': missed / (samples + missed),
            'jitter_p50_s': 1e-5, 'jitter_p99_s': 2e-3}  # fmt: skip


def test_a_loop_that_missed_over_one_percent_is_named_with_its_counts():
    report = {'loops': {'position_controller': _loop(1000, 5), 'attitude_controller': _loop(1840, 160)}}
    lines = missed_sample_warnings(report)
    assert len(lines) == 1
    assert lines[0].startswith('attitude_controller missed 8.0 % of its samples (160 of 2000)')


def test_no_warning_at_one_percent_or_without_loop_reports():
    assert missed_sample_warnings({'loops': {'attitude_controller': _loop(990, 10)}}) == []
    assert missed_sample_warnings({'loops': {'attitude_controller': None}}) == []
    assert missed_sample_warnings({}) == []


def test_loop_text_shows_counts_and_jitter_in_ms():
    text = loop_text('attitude_controller', _loop(1840, 160))
    assert 'missed 160 (8.0 %)' in text and 'late 3' in text and 'p50/p99 0.01/2.00 ms' in text
