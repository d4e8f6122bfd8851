"""Each package.xml declares what its code imports: ``rosdep install
--from-paths src`` must leave a workspace whose nodes and commands import (README.md). The
imports are read from the sources; the name map below, from import name to rosdep key, is the
reviewed part."""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import ROOT
from sourcetree import PACKAGES, imported_modules

# Import name -> rosdep key, where the two differ (a ROS package's key is its own name).
ROSDEP_KEY = {
    'numpy': 'python3-numpy',
    'numba': 'python3-numba',
    'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib',
    'tqdm': 'python3-tqdm',
    'pytest': 'python3-pytest',
    'hypothesis': 'python3-hypothesis',
    'mcap': 'mcap-ros2-support',  # rosdep's pip key; it installs mcap, which is what we import
}
# Imported, but rosdep has no key for them: the README's ROS-install path says how to get them.
NO_ROSDEP_KEY = {'dask', 'distributed'}


def _imports(package: str, tests: bool) -> dict[str, Path]:
    """Non-standard-library names the package's sources (or its tests) import -> one importer."""
    out: dict[str, Path] = {}
    for path in sorted((ROOT / 'src' / package).rglob('*.py')):
        in_test = 'test' in path.relative_to(ROOT / 'src' / package).parts[:-1]
        if in_test != tests or path.name == 'setup.py':
            continue
        for name in (
            {name.split('.')[0] for name in imported_modules(path)}
            - set(sys.stdlib_module_names)
            - {package, 'conftest'}
        ):
            out.setdefault(name, path)
    return out


def _declared(package: str, *tags: str) -> set[str]:
    root = ET.parse(ROOT / 'src' / package / 'package.xml').getroot()
    return {e.text.strip() for e in root if e.tag in tags}


@pytest.mark.parametrize('package', PACKAGES)
def test_package_xml_declares_every_run_time_import(package):
    declared = _declared(package, 'depend', 'exec_depend')
    for name, importer in _imports(package, tests=False).items():
        if name in NO_ROSDEP_KEY:
            continue
        key = ROSDEP_KEY.get(name, name)
        assert key in declared, f'{importer.relative_to(ROOT)} imports {name}: add <exec_depend>{key}</exec_depend>'


@pytest.mark.parametrize('package', PACKAGES)
def test_package_xml_declares_every_test_import(package):
    declared = _declared(package, 'depend', 'exec_depend', 'test_depend')
    for name, importer in _imports(package, tests=True).items():
        key = ROSDEP_KEY.get(name, name)
        assert name in NO_ROSDEP_KEY or key in declared, f'{importer.relative_to(ROOT)} imports {name}: add {key}'


def test_what_rosdep_cannot_install_is_said_in_the_readme():
    readme = (ROOT / 'README.md').read_text()
    for name in NO_ROSDEP_KEY:
        assert name in readme, f'README.md does not say how to get {name} (no rosdep key)'


def test_the_key_map_names_only_packages_something_imports():
    imported = set().union(*(_imports(p, tests=t) for p in PACKAGES for t in (False, True)))
    assert set(ROSDEP_KEY) | NO_ROSDEP_KEY <= imported, sorted(set(ROSDEP_KEY) - imported)
