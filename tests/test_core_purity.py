"""No core module imports rclpy, directly or through what it imports (ISSUE 2 section 2)."""
import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORE_DIRS = sorted(ROOT.glob('src/*/*/core'))


def _modules():
    for d in CORE_DIRS:
        for path in d.rglob('*.py'):
            yield path


def test_there_is_a_core_in_every_code_package():
    names = {d.parent.name for d in CORE_DIRS}
    assert {'quad_msgs_util', 'quad_plant', 'quad_position_ctl', 'quad_attitude_ctl', 'quad_bringup'} <= names


def test_no_core_source_names_rclpy_or_ros_messages():
    for path in _modules():
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for n in names:
                top = n.split('.')[0]
                assert top != 'rclpy' and not top.endswith('_msgs'), f'{path} imports {n}'


def test_importing_every_core_module_loads_no_rclpy():
    modules = []
    for path in _modules():
        pkg_root = next(p for p in path.parents if p.name == 'core').parent
        dotted = '.'.join((pkg_root.name,) + path.relative_to(pkg_root).with_suffix('').parts)
        modules.append(dotted.removesuffix('.__init__'))
    code = ('import importlib, sys\n'
            f'for m in {modules!r}: importlib.import_module(m)\n'
            'bad = sorted(m for m in sys.modules if m.split(".")[0] == "rclpy" or m.endswith("_msgs"))\n'
            'print(",".join(bad))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '', out.stdout
