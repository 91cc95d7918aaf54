"""Keep numba's on-disk cache consistent across the package's compiled modules.

numba invalidates a cached function only when its own source file changes,
not when a compiled function it calls (in another module) does; a stale
cache then runs old machine code against new array layouts. Before any
kernel is compiled, this compares a hash of every module holding compiled
code with the one stored beside the cache and clears the package's cache
files when they differ.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent
KERNEL_MODULES = ("engine.py", "acoustics/usbl.py", "acoustics/channel.py", "guidance/control.py",
                  "guidance/__init__.py", "vehicles/kinematic.py", "vehicles/__init__.py",
                  "constants.py", "state.py", "ocean/seafloor.py", "ocean/currents.py",
                  "collisions.py")  # fmt: skip


def ensure_consistent() -> None:
    digest = hashlib.sha256()
    for name in KERNEL_MODULES:
        digest.update((ROOT / name).read_bytes())
    stamp = ROOT / "__pycache__" / "kernels.sha256"
    want = digest.hexdigest()
    try:
        if stamp.read_text() == want:
            return
    except OSError:
        pass
    try:
        for f in ROOT.rglob("__pycache__/*.nb[ic]"):
            f.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(want)
    except OSError:  # a read-only install: numba falls back to its user cache
        pass
