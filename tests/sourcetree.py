"""What the layout and dependency tests read from the tree: the packages under src/ and the
names each Python file imports (absolute imports, also those inside functions)."""

from __future__ import annotations

import ast
from pathlib import Path

from conftest import ROOT

PACKAGES = sorted(p.name for p in (ROOT / 'src').iterdir() if (p / 'package.xml').is_file())


def imported_modules(path: Path) -> list[str]:
    """Every module path imports, dotted as written (``a.b`` from ``import a.b`` or ``from a.b``)."""
    names = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.append(node.module)
    return names
