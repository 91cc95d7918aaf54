"""How fleet compiles its kernels: numba, cached, without reference counting, specialised per feature.

Two decorators (docs/decisions/0003):

* :func:`compiled` is ``numba.njit`` with the disk cache and without numba's
  reference counting (``_nrt=False``). The kernels only read and write arrays
  they are given, never allocate, so counting references buys nothing, and it
  costs: an array passed to an inlined helper is increfed and decrefed on
  every call, atomically, which made a records-based kernel five times slower
  than the same loop on bare arrays (measured: 8.6e6 against 6.5e7 steps/s).
  Where a numba release lacks the option, kernels compile with counting on
  (correct, slower).
  Helpers are inlined by numba's typed inliner (``register_jitable``), never
  by its untyped one (``njit(inline=...)``): mixing the two dropped the writes
  of an inlined loop in numba 0.68 (block labels of the two passes collide).
* :func:`optional` makes a compiled function of a record that may be None:
  numba picks, when it compiles the caller, the function itself or the
  ``absent`` one (``numba.extending.overload`` on the argument's type), and
  inlines it. A scenario without terrain, a channel or a shared current thus
  runs a kernel in which those processes do not exist.
"""

from __future__ import annotations

import inspect
import warnings

from numba import njit, types
from numba.core.cpu import CPUTargetOptions
from numba.core.errors import NumbaIRAssumptionWarning
from numba.extending import overload, register_jitable

# numba's SSA pass flags variables of helpers inlined at the typed stage as "not in scope"
# (a pedantic internal check; the code it compiles is correct: the tests compare the kernel
# with a slow reference loop and with numpy's own generators, bit for bit)
warnings.filterwarnings("ignore", message=r"variable '.*' is not in scope", category=NumbaIRAssumptionWarning)

#: options of every compiled kernel function
JIT_OPTIONS: dict = {"cache": True}
if hasattr(CPUTargetOptions, "_nrt"):
    JIT_OPTIONS["_nrt"] = False
#: and of the helpers inlined into them (compiled as part of their callers, cached with them)
_INLINE_OPTIONS = {k: v for k, v in JIT_OPTIONS.items() if k != "cache"}


def compiled(fn=None, *, inline: bool = False, nogil: bool = False):
    """``numba.njit`` with fleet's options; ``nogil``: release the GIL.

    ``inline``: a helper inlined into the compiled code that calls it
    (``numba.extending.register_jitable``; typed inlining, the same mechanism
    as :func:`optional`, so the two mix safely); called from Python it runs as
    plain Python.
    """

    def wrap(f):
        if inline:
            return register_jitable(inline="always", **_INLINE_OPTIONS)(f)
        opts = dict(JIT_OPTIONS)
        if nogil:
            opts["nogil"] = True
        return njit(**opts)(f)

    return wrap(fn) if fn is not None else wrap


def optional(absent):
    """Decorator: the compiled function runs when its first argument is a record, ``absent`` when it is None.

    Both take the same arguments; the choice is made when the caller is
    compiled, and the chosen one is inlined. The decorated name is a stub
    that only compiled code can call.
    """

    def wrap(present):
        sig = inspect.signature(present)
        names = ", ".join(sig.parameters)
        first = next(iter(sig.parameters))
        ns: dict = {"types": types, "absent": absent, "present": present}
        exec(f"def stub({names}):\n    raise TypeError('{present.__name__} runs in compiled code only')\n", ns)
        exec(f"def choose({names}):\n    return absent if isinstance({first}, types.NoneType) else present\n", ns)
        stub = ns["stub"]
        stub.__name__, stub.__qualname__, stub.__doc__ = present.__name__, present.__qualname__, present.__doc__
        stub.__module__ = present.__module__
        overload(stub, inline="always", jit_options=_INLINE_OPTIONS)(ns["choose"])
        return stub

    return wrap
