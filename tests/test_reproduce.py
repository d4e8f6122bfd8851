"""``./quad reproduce``: one row per target with the paper's figure, ours and whether
we meet it, and the figures. Papers 002 and 003 here (about 30 s); 000's targets are
tests/test_paper000.py, 001's tests/test_montecarlo.py (the full runs take minutes)."""

import json

import pytest
from conftest import run_quad

pytestmark = pytest.mark.slow


def test_reproduce_002_and_003_meets_every_target_and_writes_figures(tmp_path):
    out = run_quad('reproduce', '002', '003', '--json', '--out', str(tmp_path))
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    rows = result['rows']
    assert {r['paper'] for r in rows} == {'002', '003'}
    assert all(set(r) >= {'paper', 'metric', 'paper_value', 'ours', 'met'} for r in rows)
    assert all(r['met'] for r in rows), [r for r in rows if not r['met']]
    # Each 'met' checked here against the paper's figures written in the test, not trusted.
    by = {(r['paper'], key): r for r in rows for key in ('steady-state error', 'robust better', 'per 10,000',
                                                         'largest position error', 'minimum inter-event')
          if key in r['metric']}  # fmt: skip
    assert len(by) == 5, sorted(by)
    steady = by['002', 'steady-state error']['ours']
    assert all(e <= bound for e, bound in zip(steady, (0.2, 0.3, 0.04), strict=True)), steady
    robust = by['002', 'robust better']['ours']
    assert all(r < n for r, n in zip(robust['robust'], robust['nominal'], strict=True)), robust
    assert by['003', 'per 10,000']['paper_value'] == 778 and by['003', 'per 10,000']['ours'] <= 778
    assert by['003', 'largest position error']['ours'] < 0.03
    assert by['003', 'minimum inter-event']['ours'] > 0
    for f in result['figures']:
        assert (tmp_path / f.split('/')[-1]).stat().st_size > 20000


def test_unknown_paper_is_one_line_and_exit_2():
    out = run_quad('reproduce', '004')
    assert out.returncode == 2 and 'unknown paper' in out.stderr
