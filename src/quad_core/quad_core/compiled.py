"""Compiled kernels: one Python source per kernel, compiled to machine code by numba when it is
installed (docs/architecture.md, "Compiled kernels").

A kernel is a plain Python function on floats and numpy arrays, written in the subset numba
compiles (loops over rows, tuples of floats, no Python objects). `kernel` compiles it and caches
the machine code beside the source (or in numba's per-user cache when that folder is not
writable): the first import on a machine compiles (seconds), later ones load the cache.
Without numba, or with QUAD_JIT=0 in the environment, the same function runs as Python: the
results are the same (tested), only slower, and one line on stderr says so.

Why: the batch integrators spend their time in numpy's per-call overhead (a hundred calls per
1 ms step, each on 500-element arrays); a loop over rows compiled once does the same arithmetic
without it.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import TypeVar

F = TypeVar('F', bound=Callable)


def _numba():
    if os.environ.get('QUAD_JIT', '1') == '0':
        return None
    try:
        import numba
    except ImportError:
        return None
    return numba


_NUMBA = _numba()
COMPILED = _NUMBA is not None
_warned = False


def kernel(fn: F | None = None, *, signature: str | None = None) -> F | Callable[[F], F]:
    """fn compiled by numba (nopython, cached), or fn itself without numba; the Python function
    stays reachable as `.py_func` either way. With a signature (numba's notation, e.g.
    'void(f8[:, :], f8)') it is compiled when its module is imported, so that a node never
    stalls on a compilation in flight, and it takes exactly those types (here float64 arrays of
    that many dimensions, in any memory layout); without one it is compiled for the types of its
    first call (the helpers that kernels call)."""
    if fn is None:
        return lambda f: kernel(f, signature=signature)
    if _NUMBA is None:
        return _interpreted(fn)
    if signature is None:
        return _NUMBA.njit(cache=True)(fn)
    return _NUMBA.njit(signature, cache=True)(fn)


def _interpreted(fn: F) -> F:
    def run(*args, **kwargs):
        global _warned
        if not _warned:
            _warned = True
            why = 'QUAD_JIT=0' if os.environ.get('QUAD_JIT') == '0' else 'numba is not installed'
            print(f'quad_core: {why}: kernels run as Python (same results, several times slower)', file=sys.stderr)
        return fn(*args, **kwargs)

    run.py_func = fn
    run.__name__, run.__doc__, run.__wrapped__ = fn.__name__, fn.__doc__, fn
    return run
