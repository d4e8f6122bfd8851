"""Do the exact pins of requirements.txt resolve for every CPython that Jazzy's wheels exist for?

    python3 tools/check_python_pins.py [3.11 3.12 3.13]

For each version, asks pip (``install --dry-run`` for that interpreter on x86_64 Linux, nothing
installed) to resolve every pin, and reports the result and any pin that would come as a source
archive instead of a wheel. Exit 1 if a version does not resolve. Needs network access to PyPI.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VERSIONS = ('3.11', '3.12', '3.13')
# Every manylinux level a wheel may carry that an x86_64 Ubuntu 24.04 or Debian 12 box accepts.
PLATFORMS = [f'manylinux_2_{g}_x86_64' for g in (17, 24, 26, 27, 28, 31, 34, 35, 36, 39)]
PLATFORMS += ['manylinux2014_x86_64', 'linux_x86_64']


def check(version: str) -> tuple[bool, str]:
    with tempfile.TemporaryDirectory() as target:
        cmd = [sys.executable, '-m', 'pip', 'install', '--dry-run', '--ignore-installed', '--no-deps']
        cmd += ['--prefer-binary', '--disable-pip-version-check', '--python-version', version, '--target', target]
        cmd += [a for p in PLATFORMS for a in ('--platform', p)]
        cmd += ['-r', str(ROOT / 'requirements.txt')]
        out = subprocess.run(cmd, capture_output=True, text=True)
    text = out.stdout + out.stderr
    if out.returncode != 0:
        errors = [line for line in text.splitlines() if line.startswith('ERROR')]
        return False, errors[0] if errors else f'pip exited {out.returncode}'
    sdists = sorted(set(re.findall(r'(?:Downloading|Using cached) (\S+\.(?:tar\.gz|zip))', text)))
    planned = re.search(r'Would install (.*)', text)
    n = len(planned.group(1).split()) if planned else 0
    return True, f'{n} pins resolve' + (f'; from source: {", ".join(sdists)}' if sdists else ', all as wheels')


def main(argv: list[str]) -> int:
    ok = True
    for version in argv or VERSIONS:
        good, what = check(version)
        ok &= good
        print(f'CPython {version}: {"ok" if good else "FAILS"}: {what}')
    return 0 if ok else 1


if __name__ == '__main__':
    raise SystemExit(main(sys.argv[1:]))
