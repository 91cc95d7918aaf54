"""Scenario files: load, override, validate, hash."""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from fleet.scenario.schema import SCHEMA_VERSION, Scenario
from fleet.scenario.yamlio import InputError, apply_overrides, locate, read_yaml

__all__ = [
    "SCHEMA_VERSION",
    "InputError",
    "Scenario",
    "load_scenario",
    "validate_data",
    "scenario_sha256",
    "format_validation_error",
]

_FRIENDLY = {
    "extra_forbidden": "unknown field",
    "missing": "required field is missing",
}


def format_validation_error(
    exc: ValidationError,
    source: str,
    lines: dict[tuple, int],
    overridden: set[tuple] = frozenset(),
) -> InputError:
    """Turn pydantic's first error into a one-line :class:`InputError`."""
    errors = exc.errors(include_url=False)
    err = errors[0]
    loc = tuple(err["loc"])
    field = ".".join(str(p) for p in loc) or "(root)"
    msg = _FRIENDLY.get(err["type"], err["msg"])
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    if err["type"] not in ("missing", "extra_forbidden") and "input" in err:
        value = err["input"]
        if not isinstance(value, (dict, list)):
            msg = f"{msg} (got {value!r})"
    if any(loc[: len(p)] == p for p in overridden):
        msg += " (from --set)"
    if len(errors) > 1:
        msg += f" (and {len(errors) - 1} more error{'s' if len(errors) > 2 else ''})"
    return InputError(source, locate(loc, lines), field, msg)


def validate_data(
    model: type[BaseModel],
    data: Any,
    source: str,
    lines: dict[tuple, int] | None = None,
    overridden: set[tuple] = frozenset(),
    base_dir: str | Path | None = None,
) -> Any:
    """Validate plain data into ``model``; raise a one-line InputError.

    ``base_dir``: where relative file paths in the data are resolved from.
    """
    lines = lines or {(): 1}
    if not isinstance(data, dict):
        raise InputError(source, 1, "(root)", "expected a mapping at the top level")
    try:
        return model.model_validate(data, context={"base_dir": base_dir})
    except ValidationError as exc:
        raise format_validation_error(exc, source, lines, overridden) from None


def load_scenario(
    path: str | Path, overrides: list[str] | dict[str, Any] | None = None
) -> Scenario:
    """Read, override and validate a scenario file.

    ``overrides`` is a list of ``"dotted.path=value"`` strings (values parsed as
    YAML scalars) or a dict of dotted paths to values; they are applied before
    validation. Raises :class:`InputError` (one line: ``FILE:LINE: field: msg``).
    """
    source = str(path)
    data, lines = read_yaml(path)
    data, touched = apply_overrides(data, overrides, source)
    return validate_data(Scenario, data, source, lines, touched, base_dir=Path(path).parent)


def scenario_sha256(scenario: Scenario) -> str:
    """SHA-256 of the validated scenario's canonical JSON (after overrides)."""
    return hashlib.sha256(scenario.model_dump_json().encode()).hexdigest()
