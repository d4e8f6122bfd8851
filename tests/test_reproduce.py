"""``./quad reproduce``: one row per target with the paper's figure, ours and whether
we meet it, and the figures. Papers 002 and 003 in full (about 30 s); 000 in full and 001 with a
Monte Carlo of 4 runs instead of 1000 (about 2 minutes; the full figures are in docs/results.md)."""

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


def test_reproduce_000_and_001_paths_meet_the_papers_figures(tmp_path):
    out = run_quad('reproduce', '000', '001', '--runs', '4', '--json', '--out', str(tmp_path), timeout=900)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    rows = {(r['paper'], r['metric']): r for r in result['rows']}
    settling = [r['ours'] for (paper, metric), r in rows.items() if paper == '000' and 'settling' in metric]
    steady = [r['ours'] for (paper, metric), r in rows.items() if paper == '000' and 'steady-state' in metric]
    # Paper 000: settling under 2 s without and under 3 s with Delta g (its Figs. 3-6 and text);
    # "about zero" steady state read as below 4e-3 (measured 2e-4 and 4e-4).
    assert len(settling) == 2 and settling[0] < 2.0 and settling[1] < 3.0 and settling[1] > settling[0]
    assert len(steady) == 2 and all(0 <= e < 4e-3 for e in steady)
    share = [r['ours'] for (paper, metric), r in rows.items() if paper == '001' and 'share of 4' in metric]
    assert share == [1.0]  # every draw within 5 cm / 2 deg (paper: the spec on 1000 runs)
    ise = [r['ours'] for (paper, metric), r in rows.items() if paper == '001' and 'ISE' in metric]
    assert len(ise) == 2
    for by_cascade in ise:  # the cascade far below both compared methods on the same draws
        assert by_cascade['hinf001'] < 0.5 * min(by_cascade['rct002'], by_cascade['pd']), by_cascade
    assert sorted(f.split('/')[-1] for f in result['figures']) == ['paper000.png', 'paper001_montecarlo.png']
    for f in result['figures']:
        assert (tmp_path / f.split('/')[-1]).stat().st_size > 20000


def test_unknown_paper_is_one_line_and_exit_2():
    out = run_quad('reproduce', '004')
    assert out.returncode == 2 and 'unknown paper' in out.stderr
