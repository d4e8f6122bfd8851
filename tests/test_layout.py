"""The package layout a maintainer relies on (docs/architecture.md, "Where things live"): every
``core``, all of quad_core and all of quad_lab are ROS-free, each package does one job and
imports only what its job needs, the node list and the parameter rule exist once, quad_core
installs alone, and nothing cites a file that is not in the repository."""

import ast
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import ROOT
from sourcetree import PACKAGES, imported_modules

PURE_DIRS = sorted(ROOT.glob('src/*/*/core')) + [ROOT / 'src/quad_core/quad_core']


def _modules(dirs):
    for d in dirs:
        yield from sorted(d.rglob('*.py'))


def test_every_code_package_has_a_pure_core():
    names = {d.parent.name for d in PURE_DIRS}
    assert {'quad_core', 'quad_plant', 'quad_position_ctl', 'quad_attitude_ctl', 'quad_lab'} <= names


def test_no_pure_module_names_rclpy_or_ros_messages():
    for path in _modules(PURE_DIRS):
        for n in imported_modules(path):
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
        assert not any(n.split('.')[0] == 'quad_plant' for n in imported_modules(path)), f'{path} imports quad_plant'
    deps = [e.text for e in ET.parse(ROOT / 'src' / package / 'package.xml').getroot() if e.tag.endswith('depend')]
    assert 'quad_plant' not in deps and 'quad_core' in deps


NODE_PACKAGES = ('quad_plant', 'quad_position_ctl', 'quad_attitude_ctl')


def _source_files(package: str) -> list[Path]:
    """The installed Python of a package: its sources without its tests."""
    return [p for p in sorted((ROOT / 'src' / package).rglob('*.py')) if 'test' not in p.relative_to(ROOT).parts[2:-1]]


def _imported_packages(package: str) -> dict[str, Path]:
    """Top-level names the package imports anywhere in its sources -> a file that imports it."""
    out = {}
    for path in _source_files(package):
        for name in imported_modules(path):
            out.setdefault(name.split('.')[0], path)
    return out


@pytest.mark.parametrize('package', PACKAGES)
def test_no_installed_package_imports_the_test_kit(package):
    """Fault injectors and soak drivers exist for tests and benches (testkit/), not the product."""
    imported = _imported_packages(package)
    assert 'quad_testkit' not in imported, imported.get('quad_testkit')


@pytest.mark.parametrize('package', [*NODE_PACKAGES, 'quad_msgs_util', 'quad_node_framework'])
def test_node_packages_import_no_runner_lab_bag_or_composition(package):
    imported = _imported_packages(package)
    for above in ('quad_runner', 'quad_lab', 'quad_bag', 'quad_cascade', 'quad_bringup', 'quad_testkit'):
        assert above not in imported, f'{imported[above]} imports {above}'


def test_quad_bringup_holds_launch_and_config_only():
    base = ROOT / 'src/quad_bringup'
    allowed = ('package.xml', 'setup.py', 'setup.cfg', 'resource/*', 'launch/*.launch.py', 'launch/*.launch.xml')
    for path in base.rglob('*'):
        if path.is_file() and '__pycache__' not in path.parts:
            rel = path.relative_to(base)
            assert any(rel.match(a) for a in allowed) or rel.match('config/*.yaml'), rel


def test_no_package_holds_more_than_a_third_of_the_source_lines():
    lines = {p: sum(len(f.read_text().splitlines()) for f in _source_files(p)) for p in PACKAGES}
    total = sum(lines.values())
    for package, n in lines.items():
        assert n <= total / 3, f'{package}: {n} of {total} source lines'


def test_the_lab_imports_no_ros():
    """quad_lab is the ROS-free experiment platform: importing every module of it (its own
    commands included) loads no rclpy and no message package."""
    base = ROOT / 'src/quad_lab'
    modules = [
        '.'.join(p.relative_to(base).with_suffix('').parts).removesuffix('.__init__') for p in _source_files('quad_lab')
    ]
    modules = [m for m in modules if m != 'setup' and not m.endswith('__main__')]
    code = (
        'import importlib, sys\n'
        f'for m in {modules!r}: importlib.import_module(m)\n'
        'print(",".join(sorted(m for m in sys.modules if m.split(".")[0] == "rclpy" or m.endswith("_msgs"))))'
    )
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '', out.stdout
    assert 'quad_lab.core.lockstep' in modules and 'quad_lab.cli.sim' in modules


def _string_constants(node: ast.AST) -> set[str]:
    """The strings of a tuple, list or set literal (a dict keyed by node names is a parameter
    table, not a list of nodes to start)."""
    elts = getattr(node, 'elts', [])
    return {e.value for e in elts if isinstance(e, ast.Constant) and isinstance(e.value, str)}


def test_the_cascade_nodes_are_listed_once():
    """quad_cascade/nodes.py is the one list of the cascade's nodes: no other source of the
    product names a node's package and executable together (a launch file that starts a node not
    taken from the list, say) or lists all of the cascade's nodes."""
    from quad_cascade.nodes import BAG_NODES, CASCADE, VEHICLE

    one_list = ROOT / 'src/quad_cascade/quad_cascade/nodes.py'
    names = {spec.name for spec in CASCADE}
    pairs = {(spec.package, spec.executable) for spec in (*CASCADE, *BAG_NODES, VEHICLE)}
    sources = [p for pkg in PACKAGES for p in _source_files(pkg)] + sorted((ROOT / 'src').glob('*/launch/*.py'))
    for path in sources:
        if path == one_list:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call):
                found = [k.value for k in node.keywords] + list(node.args)
                found = {v.value for v in found if isinstance(v, ast.Constant) and isinstance(v.value, str)}
            else:
                found = _string_constants(node)
            assert not names <= found, f'{path.relative_to(ROOT)}:{node.lineno} lists the cascade'
            assert not any({a, b} <= found for a, b in pairs), f'{path.relative_to(ROOT)}:{node.lineno} names a node'
    assert [s.name for s in CASCADE] == ['plant', 'attitude_controller', 'position_controller']  # start order


def test_a_parameter_rule_is_read_in_one_place():
    """The range, choices and length of a parameter are checked by quad_core.params.check_value
    alone; the other modules that read a field's rule describe it (the node's descriptor, the
    docs table) or test it (the contract helper), and none compares against it."""
    readers = {
        'src/quad_core/quad_core/params.py',
        'src/quad_core/quad_core/testing.py',
        'src/quad_node_framework/quad_node_framework/node_support.py',
        'src/quad_runner/quad_runner/describe.py',
    }
    rule = re.compile(r"\[\s*'(lo|hi|choices|length)'\s*\]|\.get\(\s*'(lo|hi|choices|length)'")
    for package in PACKAGES:
        for path in _source_files(package):
            rel = str(path.relative_to(ROOT))
            if rule.search(path.read_text()):
                assert rel in readers, f'{rel} reads a parameter rule: check it with quad_core.params.check_value'


def test_the_layout_table_of_the_docs_is_the_tree():
    """docs/architecture.md's "Where things live" names each package under src/ once."""
    text = (ROOT / 'docs/architecture.md').read_text().split('### Where things live', 1)[1].split('\n## ', 1)[0]
    rows = re.findall(r'^\| `([a-z_]+)` \|', text, flags=re.M)
    assert sorted(rows) == PACKAGES and len(rows) == len(set(rows)), rows
    assert (ROOT / 'testkit/quad_testkit').is_dir() and 'testkit/quad_testkit/' in text


def test_quad_core_declares_no_ros_dependency():
    deps = [e.text for e in ET.parse(ROOT / 'src/quad_core/package.xml').getroot() if e.tag.endswith('depend')]
    assert set(deps) <= {'python3-numpy', 'python3-numba', 'python3-pytest', 'python3-hypothesis'}, (
        deps
    )  # none of them ROS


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


# A function's code lines (its docstring left out) above which it is split; a longer one is named
# here with the reason it stays whole.
LONGEST_FUNCTION_LINES = 60
LONG_FUNCTIONS: dict[str, str] = {}


def _code_lines(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    body = fn.body
    if body and isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], 'value', None), ast.Constant):
        doc = body[0]
        return fn.end_lineno - fn.lineno + 1 - (doc.end_lineno - doc.lineno + 1)
    return fn.end_lineno - fn.lineno + 1


def test_no_function_is_longer_than_a_screen():
    long = []
    for path in sorted((ROOT / 'src').rglob('*.py')):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and _code_lines(node) > LONGEST_FUNCTION_LINES:
                where = f'{path.relative_to(ROOT)}:{node.name}'
                if where not in LONG_FUNCTIONS:
                    long.append(f'{where} ({_code_lines(node)} lines)')
    assert not long, f'split these, or name them with a reason in LONG_FUNCTIONS: {long}'


# Outside the CLI (each command loads what it needs when it runs: ./quad --help 0.34 s against
# 1.6-1.8 s, docs/results.md "Start-up") and the launch files, a function imports only these
# modules itself, each slow to import or optional and needed by one path (measured here), or
# names the import cycle it breaks on its line.
LAZY_IMPORTS = {
    'matplotlib': 'plots only; 0.3-0.5 s',
    'dask': 'the dask backend only; about 1 s with distributed',
    'distributed': 'the dask backend only',
    'numba': 'optional: QUAD_JIT=0 or not installed',
    'importlib.metadata': 'the registries and the command list only; 0.1 s',
    'mcap': 'bag writing and reading only; mcap.writer 0.26 s',
    'rclpy.serialization': 'the bag library reads bags without rclpy; only decoding needs it',
    'rclpy.experimental': 'may be missing: tried, with the classic executor as fallback',
}


def _function_imports(tree: ast.AST):
    for fn in ast.walk(tree):
        if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
            for node in ast.walk(fn):
                if isinstance(node, ast.Import):
                    yield node, [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom):
                    yield node, [node.module or '']


def test_imports_are_at_the_top_unless_measured_lazy():
    lazy = []
    for path in sorted((ROOT / 'src').rglob('*.py')):
        rel = path.relative_to(ROOT).as_posix()
        if '/cli/' in rel or '/launch/' in rel or '/test/' in rel:
            continue
        text = path.read_text()
        lines = text.splitlines()
        for node, modules in _function_imports(ast.parse(text, rel)):
            if '# cycle' in lines[node.lineno - 1]:
                continue
            for module in modules:
                if not any(module == m or module.startswith(m + '.') for m in LAZY_IMPORTS):
                    lazy.append(f'{rel}:{node.lineno} {module}')
    assert not lazy, f'import these at the top of their module, or say why in LAZY_IMPORTS: {sorted(set(lazy))}'
