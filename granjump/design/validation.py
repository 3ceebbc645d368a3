"""Checking a configuration against ``workflow/schemas/config.schema.yaml``, with one clear line.

The Snakefile and ``granjump design`` both call :func:`validate_config`, so a bad value stops
either before anything runs, with a message naming the key, the value and the rule it breaks.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from granjump.errors import InputError

#: The configuration schema, shipped with the workflow beside the package.
SCHEMA_PATH = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"


def load_schema(path: str | Path = SCHEMA_PATH) -> dict[str, Any]:
    """The configuration schema as a mapping."""
    import yaml

    with open(path, encoding="utf-8") as handle:
        return yaml.safe_load(handle)


def validate_config(config: Mapping[str, Any], schema: Mapping[str, Any] | None = None) -> None:
    """Raise :class:`granjump.errors.InputError` naming the first bad key of ``config``, if any.

    The message reads ``config key defaults.e: 1.3 is greater than the maximum of 1 (normal restitution
    coefficient e of a binary collision; unit 1)``.
    Of several errors the deepest (most specific) one is reported.
    """
    import jsonschema

    schema = load_schema() if schema is None else schema
    validator = jsonschema.Draft202012Validator(schema)
    error = jsonschema.exceptions.best_match(validator.iter_errors(dict(config)))
    if error is None:
        return
    location = ".".join(str(part) for part in error.absolute_path) or "(top level)"
    about = [error.schema[key] for key in ("description",) if key in error.schema]
    about += [f"unit {error.schema['unit']}"] if "unit" in error.schema else []
    hint = f" ({'; '.join(about)})" if about else ""
    raise InputError(f"config key {location}: {error.message}{hint}")
