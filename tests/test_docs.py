"""The README and docs/ stay true: the first commands, the length, the parameter tables generated
from the code, and every local file they link to exists."""

import re

from conftest import ROOT, run_quad

README = (ROOT / 'README.md').read_text()
DOCS = sorted((ROOT / 'docs').glob('*.md'))


def test_readme_opens_with_make_demo_then_make_test():
    block = re.search(r'```\n(.*?)```', README, re.S).group(1).split('\n')
    assert [line for line in block if line.strip()] == ['make demo', 'make test']
    assert README.index('```') < 200  # within the first lines, not after an introduction


def test_readme_is_short():
    assert len(README.splitlines()) <= 200


def test_docs_hold_what_the_readme_points_to():
    names = {p.name for p in DOCS}
    assert {f'{n}.md' for n in ('papers', 'parameters', 'architecture', 'results', 'bags')} <= names


def test_parameter_tables_equal_quad_describe():
    out = run_quad('describe')
    assert out.returncode == 0, out.stderr
    text = (ROOT / 'docs' / 'parameters.md').read_text()
    section = text.split('<!-- BEGIN quad describe -->\n', 1)[1].split('\n<!-- END quad describe -->', 1)[0]
    assert section.strip() == out.stdout.strip()


def test_local_links_resolve():
    for path in [ROOT / 'README.md', *DOCS]:
        for target in re.findall(r'\]\(([^)#]+)\)', path.read_text()):
            if '://' in target:
                continue
            assert (path.parent / target).exists(), f'{path.relative_to(ROOT)} links to missing {target}'


def test_ci_runs_the_readme_test_command():
    assert 'make test' in (ROOT / '.ci' / 'run').read_text()
