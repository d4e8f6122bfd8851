"""The package layout a maintainer relies on (docs/architecture.md): every ``core`` and all of
quad_core are pure numpy, the controllers do not depend on the plant, quad_core installs alone,
and nothing cites a file that is not in the repository."""

import ast
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import ROOT

PURE_DIRS = sorted(ROOT.glob('src/*/*/core')) + [ROOT / 'src/quad_core/quad_core']


def _modules(dirs):
    for d in dirs:
        yield from sorted(d.rglob('*.py'))


def _imports(path: Path) -> list[str]:
    names = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.append(node.module)
    return names


def test_every_code_package_has_a_pure_core():
    names = {d.parent.name for d in PURE_DIRS}
    assert {'quad_core', 'quad_plant', 'quad_position_ctl', 'quad_attitude_ctl', 'quad_bringup'} <= names


def test_no_pure_module_names_rclpy_or_ros_messages():
    for path in _modules(PURE_DIRS):
        for n in _imports(path):
            top = n.split('.')[0]
            assert top != 'rclpy' and not top.endswith('_msgs'), f'{path} imports {n}'


def test_importing_every_pure_module_loads_no_rclpy():
    modules = []
    for path in _modules(PURE_DIRS):
        pkg_root = path.parents[len(path.relative_to(ROOT / 'src').parts) - 2]
        dotted = '.'.join(path.relative_to(pkg_root).with_suffix('').parts)
        modules.append(dotted.removesuffix('.__init__'))
    code = (
        'import importlib, sys\n'
        f'for m in {modules!r}: importlib.import_module(m)\n'
        'bad = sorted(m for m in sys.modules if m.split(".")[0] == "rclpy" or m.endswith("_msgs"))\n'
        'print(",".join(bad))'
    )
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '', out.stdout
    assert 'quad_core.rotations' in modules and 'quad_plant.core.dynamics' in modules


@pytest.mark.parametrize('package', ['quad_position_ctl', 'quad_attitude_ctl', 'quad_msgs_util'])
def test_controllers_and_messages_do_not_depend_on_the_plant(package):
    for path in (ROOT / 'src' / package).rglob('*.py'):
        assert not any(n.split('.')[0] == 'quad_plant' for n in _imports(path)), f'{path} imports quad_plant'
    deps = [e.text for e in ET.parse(ROOT / 'src' / package / 'package.xml').getroot() if e.tag.endswith('depend')]
    assert 'quad_plant' not in deps and 'quad_core' in deps


def test_quad_core_declares_no_ros_dependency():
    deps = [e.text for e in ET.parse(ROOT / 'src/quad_core/package.xml').getroot() if e.tag.endswith('depend')]
    assert set(deps) <= {'python3-numpy', 'python3-numba', 'python3-pytest'}, deps  # none of them ROS


def test_sources_cite_only_files_in_the_repository():
    pattern = re.compile(r'(?<!docs[/])papers\.md|shared[/]|DESIGN\.md|I[S]SUE')  # spelt so grep skips it
    files = [*ROOT.glob('src/**/*.py'), *ROOT.glob('tests/*.py'), *ROOT.glob('bench/*.py'), ROOT / 'README.md']
    files = [p for p in files if p != Path(__file__).resolve()]
    for path in files:
        for n, line in enumerate(path.read_text().splitlines(), 1):
            assert not pattern.search(line), f'{path.relative_to(ROOT)}:{n}: {line.strip()}'
    for cited in set(re.findall(r'docs/[a-z_]+\.md', ''.join(p.read_text() for p in files))):
        assert (ROOT / cited).is_file(), f'cited but missing: {cited}'


@pytest.mark.slow
def test_quad_core_installs_with_pip_beside_numpy_alone(tmp_path):
    venv = tmp_path / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', str(venv)], check=True)
    py = venv / 'bin' / 'python'
    numpy_pin = next(
        line for line in (ROOT / 'requirements.txt').read_text().splitlines() if line.startswith('numpy==')
    )
    pip = [str(py), '-m', 'pip', 'install', '-q', '--disable-pip-version-check']
    # A copy: setuptools builds inside the source folder it is given.
    source = tmp_path / 'quad_core'
    shutil.copytree(ROOT / 'src/quad_core', source, ignore=shutil.ignore_patterns('test', '__pycache__'))
    subprocess.run(pip + [numpy_pin, str(source)], check=True, timeout=600)
    code = (
        'import importlib, pkgutil, sys, quad_core\n'
        'for m in pkgutil.iter_modules(quad_core.__path__): importlib.import_module("quad_core." + m.name)\n'
        'print(sorted(k for k in sys.modules if k.split(".")[0] not in sys.stdlib_module_names '
        'and not k.startswith("_") and k.split(".")[0] not in ("numpy", "quad_core")))'
    )
    out = subprocess.run([str(py), '-c', code], capture_output=True, text=True, check=True, cwd=tmp_path)
    assert out.stdout.strip() == '[]', out.stdout
