"""Mutation score of the pure core against the fast tests (make mutation; not part of make test).

mutmut wants one flat source tree (``src/<package>/...``), while the workspace keeps each ROS
package in its own folder (``src/<package>/<package>/...``). This script stages the package
folders flat under build/mutation, runs mutmut there against the repository's own fast tests
(they import the staged copies, which mutmut puts first on sys.path), and prints the score per
module. ``--report-only`` prints the table of the last run again.

A full run takes about an hour and a half on two cores. After tests were added, ``--rerun FILE`` stages
the tree afresh and tests only the mutants FILE (the ``--json`` of an earlier run) lists as
survivors, and prints the earlier run's table with those verdicts updated: tests are only ever
added, so a mutant killed before stays killed.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STAGE = ROOT / 'build' / 'mutation'
# Every package with Python (quad_bringup has launch and config only): the fast tests import them.
PACKAGES = tuple(sorted(p.parent.name for p in ROOT.glob('src/*/package.xml') if (p.parent / p.parent.name).is_dir()))
# The pure core the score is asked for: rotations, metrics, dynamics, triggers, the controllers.
MUTATED = (
    'src/quad_core/rotations.py',
    'src/quad_core/metrics.py',
    'src/quad_plant/core/dynamics.py',
    'src/quad_attitude_ctl/core/triggers/*.py',
    'src/quad_attitude_ctl/core/controllers/*.py',
    'src/quad_position_ctl/core/controllers/*.py',
)
KILLED = {'killed', 'timeout', 'segfault', 'suspicious'}


def stage(only: tuple[str, ...] = MUTATED) -> None:
    """Copy the packages flat into STAGE and write mutmut's configuration there."""
    shutil.rmtree(STAGE, ignore_errors=True)
    for package in PACKAGES:
        shutil.copytree(ROOT / 'src' / package / package, STAGE / 'src' / package)
    shutil.copytree(ROOT / 'tests', STAGE / 'tests', ignore=shutil.ignore_patterns('__pycache__'))
    shutil.copy2(ROOT / 'pytest.ini', STAGE / 'pytest.ini')
    for package in PACKAGES:
        for test in (ROOT / 'src' / package / 'test').glob('test_*.py'):
            shutil.copy2(test, STAGE / 'tests' / test.name)
    mutated = ', '.join(f'"{m}"' for m in only)
    (STAGE / 'pyproject.toml').write_text(
        '[tool.mutmut]\n'
        'source_paths = ["src"]\n'
        f'only_mutate = [{mutated}]\n'
        'pytest_add_cli_args_test_selection = ["tests"]\n'
        'also_copy = ["pytest.ini"]\n'
        'pytest_add_cli_args = ["-m", "not graph and not slow", "-p", "no:cacheprovider", "-p", "no:randomly",'
        ' "--timeout=0"]\n'
        'use_git_change_detection = false\n'
    )


def verdicts() -> dict[str, str]:
    """Mutant name -> mutmut's status, from its result list."""
    out = subprocess.run(
        [sys.executable, '-m', 'mutmut', 'results', '--all', 'true'], cwd=STAGE, capture_output=True, text=True
    ).stdout
    found = {}
    for line in out.splitlines():
        name, _, status = line.strip().rpartition(': ')
        if name:
            found[name] = status
    return found


def per_module(found: dict[str, str]) -> dict[str, Counter]:
    counts: dict[str, Counter] = defaultdict(Counter)
    for name, status in found.items():
        counts[name.split('.x_')[0].split('.xǁ')[0]][status] += 1
    return counts


def table(counts_by_module: dict[str, Counter]) -> str:
    rows = ['| module | mutants | killed | survived | no tests | score |', '|---|---:|---:|---:|---:|---:|']
    for module, counts in sorted(counts_by_module.items()):
        total = sum(counts.values())
        killed = sum(counts[s] for s in KILLED)
        survived = counts['survived']
        untested = counts['no tests']
        rows.append(f'| {module} | {total} | {killed} | {survived} | {untested} | {killed / total:.0%} |')
    return '\n'.join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--report-only', action='store_true', help='print the table of the last run')
    parser.add_argument('--json', type=Path, help='also write the counts per module to this file')
    parser.add_argument('--max-children', type=int, default=2, help='parallel test processes (default 2)')
    parser.add_argument(
        '--only', nargs='+', metavar='GLOB', help='mutate only these files (src/<package>/...): re-run one module'
    )
    parser.add_argument('--stage', type=Path, help='staging folder (default build/mutation)')
    parser.add_argument('--rerun', type=Path, metavar='FILE', help="test again only FILE's surviving mutants")
    args = parser.parse_args(argv)
    global STAGE
    STAGE = args.stage.resolve() if args.stage else STAGE
    earlier = json.loads(args.rerun.read_text())['verdicts'] if args.rerun else None
    if not args.report_only:
        stage(tuple(args.only) if args.only else MUTATED)
        names = sorted(n for n, v in earlier.items() if v not in KILLED) if earlier else []
        run = subprocess.run(
            [sys.executable, '-m', 'mutmut', 'run', '--max-children', str(args.max_children), *names], cwd=STAGE
        )
        if run.returncode:
            return run.returncode
    found = verdicts()
    if earlier:
        found = {n: (v if v in KILLED else found.get(n, v)) for n, v in earlier.items()}
    print(table(per_module(found)))
    if args.json:
        counts = {m: dict(c) for m, c in per_module(found).items()}
        args.json.write_text(json.dumps({'modules': counts, 'verdicts': found}, indent=1, sort_keys=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
