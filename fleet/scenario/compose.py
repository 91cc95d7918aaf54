"""Scenario composition: a file names a ``base`` and overrides its fields.

    # shelf_drop.yaml
    base: ../common/reference.yaml     # relative to this file
    name: shelf drop
    ocean:
      depth_m: 150.0                   # everything else in ocean comes from the base

Merge rule: mappings merge key by key, recursively; anything else (a scalar,
a list) in the overriding file replaces the base's value whole. A base may
have its own base (a chain, at most :data:`MAX_CHAIN` files); a cycle is an
error naming the file that closes it.

Each file of the chain is read with :func:`~fleet.scenario.yamlio.read_yaml`
(its safety checks) and migrated with
:func:`~fleet.scenario.migrate.migrate_scenario` on its own, so a version-1
base still works. A file of a chain without ``schema_version`` is a fragment
and is taken as the current version (if no file of a chain names one, the
composed data gets the current version). A file without ``base`` is read
exactly as before composition existed: same data, same lines, and a missing
``schema_version`` is still an error.

Relative paths under keys named ``file`` in a base file are made absolute
against that base file's folder (the top file's are left as written: they are
resolved against its folder, the scenario's ``base_dir``, as always).

The line and file maps follow the merged data: a key's line and file are
those of the file whose value won.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fleet.scenario.migrate import migrate_scenario
from fleet.scenario.schema import SCHEMA_VERSION
from fleet.scenario.yamlio import InputError, read_yaml

#: The most files a ``base`` chain may hold (the top file included).
MAX_CHAIN = 32
#: Schema versions a file of a chain may declare (1 is migrated as it is read).
KNOWN_VERSIONS = (1, SCHEMA_VERSION)


@dataclass
class Composed:
    """Merged plain data with, for each key path, its line and the file that defined it."""

    data: Any  # merged plain data, without any 'base' key
    lines: dict[tuple, int] = field(default_factory=dict)  # key path -> line in its file
    files: dict[tuple, str] = field(default_factory=dict)  # key path -> the file that defined it


def _one_file(path: str | Path, source: str) -> tuple[Composed, Any, int | None]:
    """One file read and migrated; returns it without 'base', the base value and its line."""
    data, lines = read_yaml(path)
    data, lines = migrate_scenario(data, lines, source)
    if not isinstance(data, dict) or "base" not in data:
        return Composed(data, lines, {p: source for p in lines}), None, None
    base, line = data["base"], lines.get(("base",))
    data = {k: v for k, v in data.items() if k != "base"}
    lines = {p: n for p, n in lines.items() if p[:1] != ("base",)}
    return Composed(data, lines, {p: source for p in lines}), base, line


def _absolute_files(node: Any, folder: Path) -> None:
    """Make relative string values of keys named ``file`` absolute against ``folder``, in place."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k == "file" and isinstance(v, str) and v and not Path(v).is_absolute():
                node[k] = str((folder / v).resolve())
            else:
                _absolute_files(v, folder)
    elif isinstance(node, list):
        for v in node:
            _absolute_files(v, folder)


def named_file(folder: Path, name: str, source: str, line: int | None, field: str, must_exist: bool = True) -> Path:
    """The file a field of ``source`` names, relative to ``folder``, resolved: a one-line InputError for a name
    no file system takes (a NUL byte, too long) and, with ``must_exist``, for a missing file."""
    try:
        target = (folder / name).resolve()
        exists = target.is_file()
    except (ValueError, OSError) as exc:
        raise InputError(source, line, field, f"not a usable file name ({exc})") from None
    if must_exist and not exists:
        raise InputError(source, line, field, f"file not found: {target}")
    return target


def read_composed(path: str | Path) -> Composed:
    """Read a scenario file and the chain of files it is based on; merge them (top file wins).

    Raises :class:`InputError` (one line) for a bad file, a ``base`` that is
    not a string or names no file, a cycle, or a chain longer than
    :data:`MAX_CHAIN` files. Base files are named by their absolute path.
    """
    top = str(path)
    layers: list[Composed] = []  # top first
    chain: list[tuple[Path, str]] = []  # (resolved path, source as shown)
    source, current = top, Path(path)
    while True:
        layer, base, line = _one_file(current, source)
        if chain:  # a base file: its own relative files, its schema version
            _absolute_files(layer.data, Path(source).parent)
            version = layer.data.get("schema_version") if isinstance(layer.data, dict) else None
            if version is not None and (isinstance(version, bool) or version not in KNOWN_VERSIONS):
                raise InputError(source, layer.lines.get(("schema_version",)), "schema_version",
                                 f"Input should be {SCHEMA_VERSION} (got {version!r})")  # fmt: skip
        layers.append(layer)
        chain.append((current.resolve(), source))
        if base is None:
            break
        if not isinstance(base, str) or not base.strip():
            raise InputError(source, line, "base", f"expected the name of a scenario file, got {base!r}")
        target = named_file(Path(source).parent, base, source, line, "base", must_exist=False)
        seen = [p for p, _ in chain]
        if target in seen:
            names = [s for _, s in chain[seen.index(target):]] + [chain[seen.index(target)][1]]
            raise InputError(source, line, "base", "base cycle: " + " -> ".join(names))
        if not target.is_file():
            raise InputError(source, line, "base", f"file not found: {target}")
        if len(chain) >= MAX_CHAIN:
            raise InputError(source, line, "base", f"base chain longer than {MAX_CHAIN} files")
        source, current = str(target), target
    if len(layers) == 1:
        return layers[0]
    for layer in layers:
        if not isinstance(layer.data, dict):
            raise InputError(layer.files.get((), top), 1, "(root)", "expected a mapping at the top level")
    out = layers[-1]
    for layer in reversed(layers[:-1]):
        out = overlay(out, layer)
    if "schema_version" not in out.data:  # every file a fragment: the current version
        out.data["schema_version"] = SCHEMA_VERSION
    return out


def overlay(under: Composed, over: Composed, replace: frozenset[tuple] = frozenset()) -> Composed:
    """``over``'s fields on top of ``under``'s.

    Mappings merge recursively; anything else in ``over`` replaces ``under``'s
    value; a key path in ``replace`` that ``over`` has is replaced whole (not
    merged). A key's line and file are those of the side whose value won (a
    merged mapping's own: ``over``'s); a replaced subtree keeps none of
    ``under``'s entries below it. The result shares nothing with the inputs.
    """
    replace = frozenset(tuple(p) for p in replace)
    # decision per key path: "u" (under's subtree), "o" (over's subtree), "m" (merged mapping)
    decision: dict[tuple, str] = {}

    def merge(u: Any, o: Any, path: tuple) -> Any:
        if path in replace or not (isinstance(u, dict) and isinstance(o, dict)):
            decision[path] = "o"
            return o
        decision[path] = "m"
        out = {}
        for k, v in u.items():
            if k in o:
                out[k] = merge(v, o[k], (*path, k))
            else:
                decision[(*path, k)] = "u"
                out[k] = v
        for k, v in o.items():
            if k not in u:
                decision[(*path, k)] = "o"
                out[k] = v
        return out

    data = copy.deepcopy(merge(under.data, over.data, ()))

    def owner(path: tuple) -> str | None:
        for n in range(len(path) + 1):
            d = decision.get(path[:n])
            if d != "m":
                return d
        return "o"  # a merged mapping's own line: the overriding file's

    lines: dict[tuple, int] = {}
    files: dict[tuple, str] = {}
    for side, name in ((under, "u"), (over, "o")):
        for p, n in side.lines.items():
            if owner(p) == name:
                lines[p] = n
        for p, f in side.files.items():
            if owner(p) == name:
                files[p] = f
    return Composed(data, lines, files)
