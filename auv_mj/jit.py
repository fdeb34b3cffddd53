"""Compiled per-step arithmetic: numba's `njit`, or plain Python if AUV_MJ_NO_JIT=1.

The hydrodynamic kernels are a few hundred multiply-adds a step; in interpreted Python each
costs ~50-100 ns, compiled ~1 ns. numba compiles exactly that plain arithmetic (no hand-written
C, no build step); `cache=True` keeps the machine code in __pycache__ between runs. Setting
AUV_MJ_NO_JIT=1 runs the same functions interpreted (slow, for debugging and coverage).
"""

from __future__ import annotations

import os

if os.environ.get("AUV_MJ_NO_JIT") == "1":
    def njit(*args, **kwargs):
        if len(args) == 1 and callable(args[0]) and not kwargs:
            return args[0]
        return lambda f: f
else:
    from numba import njit as _njit

    def njit(*args, **kwargs):
        kwargs.setdefault("cache", True)
        if len(args) == 1 and callable(args[0]):
            return _njit(**kwargs)(args[0])
        return _njit(*args, **kwargs)
