"""Load and validate the workflow config against its JSON schema."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

SCHEMA_DIR = Path(__file__).resolve().parents[1] / "schemas"
SCHEMA_PATH = SCHEMA_DIR / "config.schema.json"


def load_schema(schema_dir=SCHEMA_DIR) -> dict:
    """The top-level schema with every ``sections/<name>.schema.json`` merged in as a
    required top-level key ``<name>`` (one file per stage, so stages never collide)."""
    schema_dir = Path(schema_dir)
    schema = json.loads((schema_dir / "config.schema.json").read_text())
    for section in sorted((schema_dir / "sections").glob("*.schema.json")):
        name = section.name[: -len(".schema.json")]
        body = json.loads(section.read_text())
        # A section's shared definitions go to the root's $defs, where its "#/$defs/..." refs point.
        for def_name, definition in body.pop("$defs", {}).items():
            defs = schema.setdefault("$defs", {})
            if def_name in defs:
                raise ConfigError(f"schema {section.name}: $defs/{def_name} is defined by another schema file too")
            defs[def_name] = definition
        schema["properties"][name] = body
        schema.setdefault("required", []).append(name)
    return schema


class ConfigError(ValueError):
    """A config key or value is not valid; the message names it."""


def _resolve(node, root: dict):
    """``node`` with a local ``$ref`` ("#/$defs/name", a JSON pointer into ``root``) followed."""
    while isinstance(node, dict) and "$ref" in node:
        ref = node["$ref"]
        if not ref.startswith("#/"):
            raise ConfigError(f"schema: only local $refs are supported, not {ref!r}")
        target = root
        for part in ref[2:].split("/"):
            part = part.replace("~1", "/").replace("~0", "~")
            if not isinstance(target, dict) or part not in target:
                raise ConfigError(f"schema: $ref {ref!r} points at nothing")
            target = target[part]
        node = target
    return node


def _types(node: dict, root: dict) -> set:
    node = _resolve(node, root)  # a oneOf / anyOf alternative may be a $ref
    t = node.get("type")
    types = set(t if isinstance(t, list) else [t] if t else [])
    for alt in node.get("oneOf", []) + node.get("anyOf", []):
        types |= _types(alt, root)
    if "const" in node:
        types.add(type(node["const"]).__name__.replace("str", "string"))
    if "enum" in node:
        types |= {type(v).__name__.replace("str", "string") for v in node["enum"]}
    return types


def _child(node: dict, key, root: dict):
    """The schema of ``node``'s ``key`` with its $ref followed (``node`` is resolved already: the
    walk starts at the root and goes on only through children this returns)."""
    if isinstance(key, int):
        prefix = node.get("prefixItems", [])
        sub = prefix[key] if key < len(prefix) else node.get("items")
    else:
        props = node.get("properties", {})
        extra = node.get("additionalProperties")
        sub = props[key] if key in props else extra if isinstance(extra, dict) else None
    return None if sub is None else _resolve(sub, root)


def _coerce_scalar(value: str, types: set):
    if "string" in types:
        return value
    text = value.strip()
    if "boolean" in types and text.lower() in ("true", "false"):
        return text.lower() == "true"
    if "null" in types and text.lower() in ("null", "none", "~"):
        return None
    if "integer" in types:
        try:
            return int(text)
        except ValueError:
            pass
    if "number" in types:
        try:
            return float(text)
        except ValueError:
            pass
    return value


def coerce_config_strings(cfg, schema: dict | None = None):
    """Turn strings into the numbers / booleans the schema asks for, in place.

    ``snakemake --config 'plant={dt_s: 2.5}'`` sets a nested value, but Snakemake reads the
    nested part with YAML's BaseLoader, so every scalar in it is a string ("2.5"). A string
    where the schema wants a number, integer or boolean is converted (one that does not
    parse is left as it is, for the schema to name); values the schema allows as strings
    are never touched. Top-level ``--config key=value`` values are already typed."""
    schema = load_schema() if schema is None else schema

    def walk(obj, node):
        items = obj.items() if isinstance(obj, dict) else enumerate(obj) if isinstance(obj, list) else ()
        for key, value in list(items):
            sub = _child(node, key, schema) if node else None
            if sub is None:
                continue
            if isinstance(value, str):
                obj[key] = _coerce_scalar(value, _types(sub, schema))
            else:
                walk(value, sub)

    walk(cfg, schema)
    return cfg


def validate_config(cfg: dict, schema_dir=SCHEMA_DIR) -> dict:
    """Validate ``cfg``; raise :class:`ConfigError` naming every bad key or value."""
    import jsonschema

    schema = load_schema(schema_dir)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(cfg), key=lambda e: list(e.absolute_path))
    if errors:
        lines = []
        for e in errors:
            where = ".".join(str(p) for p in e.absolute_path) or "(top level)"
            lines.append(f"  config {where}: {e.message}")
        raise ConfigError("invalid configuration:\n" + "\n".join(lines))
    return cfg


def load_config(path="config/config.yaml") -> dict:
    path = Path(path)
    try:
        cfg = yaml.safe_load(path.read_text())
    except FileNotFoundError as exc:
        raise ConfigError(f"config file {path} does not exist") from exc
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} is not valid YAML: {exc}") from exc
    if not isinstance(cfg, dict):
        raise ConfigError(f"config file {path} must hold a mapping at the top level")
    return validate_config(cfg)
