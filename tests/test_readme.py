"""The README stays true: its first commands, and the parameter tables generated from the code."""

import re

from conftest import ROOT, run_quad

README = (ROOT / 'README.md').read_text()


def test_first_code_block_is_make_demo_then_make_test():
    block = re.search(r'```\n(.*?)```', README, re.S).group(1).split('\n')
    assert [line for line in block if line.strip()] == ['make demo', 'make test']


def test_parameter_tables_equal_quad_describe():
    out = run_quad('describe')
    assert out.returncode == 0, out.stderr
    section = README.split('<!-- BEGIN quad describe -->\n', 1)[1].split('\n<!-- END quad describe -->', 1)[0]
    assert section.strip() == out.stdout.strip()


def test_ci_runs_the_readme_test_command():
    assert 'make test' in (ROOT / '.ci' / 'run').read_text()
