"""Exit the process with a given code after a delay, even while a C call holds the interpreter.

A Python timer thread needs the GIL to run; a middleware call that hangs while holding it (seen
in rclpy's teardown, docs/reliability.md: a node that does not exit) keeps such a timer from
ever firing. A POSIX timer whose expiry starts a thread of libc's own that calls ``_exit(code)``
needs no interpreter at all. Linux and glibc only (``timer_create`` with ``SIGEV_THREAD``);
elsewhere exit_later says it cannot and the caller keeps its fallback.
"""

from __future__ import annotations

import ctypes
import sys

_CLOCK_MONOTONIC = 1
_SIGEV_THREAD = 2
_armed: list = []  # keeps the timers' handles alive for the life of the process


class _SigEvent(ctypes.Structure):
    # glibc's struct sigevent on 64-bit Linux: sigval, signo, notify, then the thread-notify
    # union (function, attributes), padded to 64 bytes.
    _fields_ = [
        ('value', ctypes.c_void_p),
        ('signo', ctypes.c_int),
        ('notify', ctypes.c_int),
        ('function', ctypes.c_void_p),
        ('attributes', ctypes.c_void_p),
        ('_pad', ctypes.c_byte * 32),
    ]


class _TimeSpec(ctypes.Structure):
    _fields_ = [('sec', ctypes.c_long), ('nsec', ctypes.c_long)]


class _ITimerSpec(ctypes.Structure):
    _fields_ = [('interval', _TimeSpec), ('value', _TimeSpec)]


def exit_later(seconds: float, code: int) -> bool:
    """Arm a one-shot timer that ends the process with ``code`` in ``seconds`` (no cleanup, as
    os._exit). False if this platform has no such timer (then nothing is armed)."""
    if not sys.platform.startswith('linux') or ctypes.sizeof(ctypes.c_void_p) != 8:
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        create, settime, exit_now = libc.timer_create, libc.timer_settime, libc._exit
    except (OSError, AttributeError):
        return False
    # The notify function gets the sigval by value; _exit reads its low 32 bits (little endian).
    event = _SigEvent(value=code & 0xFFFFFFFF, notify=_SIGEV_THREAD)
    event.function = ctypes.cast(exit_now, ctypes.c_void_p).value
    timer = ctypes.c_void_p()
    if create(_CLOCK_MONOTONIC, ctypes.byref(event), ctypes.byref(timer)) != 0:
        return False
    whole = int(seconds)
    spec = _ITimerSpec(value=_TimeSpec(whole, int((seconds - whole) * 1e9)))
    if settime(timer, 0, ctypes.byref(spec), None) != 0:
        return False
    _armed.append((timer, event))
    return True
