"""Older scenario and sweep files: migrate them to the current schema, and say so.

Schema version 2 renamed the white-noise strengths, which are diffusion
strengths (m/sqrt(s)), not speeds:

* ``ocean.current.sigma_mps`` -> ``ocean.current.sigma_m_per_sqrt_s``
* ``fleet.<group>.sway_sigma_mps`` -> ``fleet.<group>.sway_sigma_m_per_sqrt_s``

A version-1 file is migrated as it is read (the values keep their meaning);
a :class:`SchemaMigrationWarning` names the keys to rename, and ``fleet``'s
commands print it as one line on stderr. A version-2 file that uses an old
name fails with an error that names the new one.
"""

from __future__ import annotations

import fnmatch
import warnings
from typing import Any

#: (dotted pattern of the old path, new last key); ``*`` matches a group name
RENAMED_IN_2 = (
    ("ocean.current.sigma_mps", "sigma_m_per_sqrt_s"),
    ("fleet.*.sway_sigma_mps", "sway_sigma_m_per_sqrt_s"),
)


class SchemaMigrationWarning(UserWarning):
    """A file written for an older schema was migrated as it was read."""


def renamed(path: tuple) -> str | None:
    """The new name of the last key of ``path`` if schema 2 renamed it."""
    dotted = ".".join(str(p) for p in path)
    for pattern, new in RENAMED_IN_2:
        if fnmatch.fnmatchcase(dotted, pattern):
            return new
    return None


def migrate_path(dotted: str) -> str:
    """A version-1 dotted field path in version-2 names (overrides and sweep axes)."""
    parts = dotted.split(".")
    new = renamed(tuple(parts))
    return ".".join([*parts[:-1], new]) if new else dotted


def migrate_scenario(data: Any, lines: dict[tuple, int], source: str) -> tuple[Any, dict[tuple, int]]:
    """Version-1 scenario data in version-2 names (same values); warns with the keys renamed."""
    if not isinstance(data, dict) or data.get("schema_version") != 1:
        return data, lines
    moved = []

    def walk(node: Any, path: tuple) -> None:
        if not isinstance(node, dict):
            return
        for key in list(node):
            new = renamed((*path, key))
            if new is not None and new not in node:
                node[new] = node.pop(key)
                moved.append(((*path, key), (*path, new)))
                continue
            walk(node[key], (*path, key))

    data = {**data, "schema_version": 2}
    import copy

    data = copy.deepcopy(data)
    walk(data, ())
    lines = dict(lines)
    for old, new in moved:
        for loc in [loc for loc in lines if loc[: len(old)] == old]:
            lines[new + loc[len(old):]] = lines.pop(loc)
    what = ", ".join(f"{'.'.join(map(str, o))} -> {n[-1]}" for o, n in moved) or "no keys renamed"
    warnings.warn(f"{source}: schema_version 1 read as 2 (rename: {what}; then set schema_version: 2)",
                  SchemaMigrationWarning, stacklevel=3)  # fmt: skip
    return data, lines
