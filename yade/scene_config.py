"""Scene config: read the JSON the workflow writes, fill defaults and check it against the
schema workflow/schemas/simulation.schema.yaml (the single source of keys, ranges and defaults)."""

import copy
import json
import math
import os

import box_floor
import yaml

SCHEMA = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), os.pardir, "workflow", "schemas", "simulation.schema.yaml"
)


# the loading keys that the deposition reads: with an early friction switch (switch_ke_ratio) the
# packing settles under φ₁ before the pre-load record; without it, none
DEPOSITION_LOADING_KEYS = ("switch_ke_ratio", "friction_deg")


def deposition_identity(raw):
    """What a Case 2 scene's deposition (and pre-load record) depends on, from the scene config as
    given: every key but `name` and the loading keys of the footing stage. Scenes with the same
    identity share one deposited packing per seed (yade/deposit.py)."""
    out = {k: v for k, v in raw.items() if k not in ("name", "loading")}
    if "loading" in raw:
        load = raw["loading"]
        early = "switch_ke_ratio" in load
        out["loading"] = {k: load[k] for k in DEPOSITION_LOADING_KEYS if k in load and early}
    return out


# What the footing's keys mean, written once for the scene and the analysis (the package reads them
# through granular.checkout: granular.scene's Footing)
UNTIL_FORCE = "until_force"  # the approach pushed at push_speed until the first reach of 2a·p


def until_force(approach):
    """Whether a `loading.approach` pushes the footing until its first reach of 2a·p (what follows
    it: `after_first_reach`)."""
    return approach == UNTIL_FORCE


def target_force(footing_width, surface_load):
    """2a·p, the vertical force per unit length (N/m) the footing is brought to."""
    return footing_width * surface_load


class ConfigError(ValueError):
    """Bad scene config; str() names the offending key."""


def non_finite_numbers(node, key=""):
    """(key, value) of every non-finite number (NaN, ±infinity) anywhere under node, each key spelt as
    the config spells it (a.b.c, a list's item a.b[1]). YAML reads .nan and .inf as floats, Python's
    json reads NaN, Infinity and 1e999 as floats, and every bound of a schema compares false with
    NaN (and .inf passes every lower one): a range check alone lets them through. The workflow's
    config check (src/granular/config_validation.py) refuses them with the same walk."""
    if isinstance(node, float) and not math.isfinite(node):
        yield key, node
    elif isinstance(node, dict):
        for name, value in node.items():
            yield from non_finite_numbers(value, f"{key}.{name}" if key else str(name))
    elif isinstance(node, (list, tuple)):
        for index, value in enumerate(node):
            yield from non_finite_numbers(value, f"{key}[{index}]")


def not_finite(key, value):
    """The message refusing one non-finite number: `young_modulus: nan is not a finite number`."""
    return f"{key}: {value!r} is not a finite number"


def refuse_non_finite(node):
    """ConfigError naming every non-finite number under node (one per line), before any other check."""
    bad = [not_finite(k, v) for k, v in non_finite_numbers(node)]
    if bad:
        raise ConfigError("\n".join(bad))


def _check(value, schema, key):
    if isinstance(value, float) and not math.isfinite(value):  # whatever the key's type: integer, enum, …
        raise ConfigError(not_finite(key, value))
    kind = schema.get("type")
    if kind == "object":
        if not isinstance(value, dict):
            raise ConfigError(f"{key}: must be a mapping, got {value!r}")
        props = schema.get("properties", {})
        for name in value:
            if name not in props:
                raise ConfigError(f"{key + '.' if key else ''}{name}: unknown key")
        out = {}
        for name, sub in props.items():
            path = f"{key}.{name}" if key else name
            if name in value:
                out[name] = _check(value[name], sub, path)
            elif "default" in sub:
                out[name] = _check(copy.deepcopy(sub["default"]), sub, path)
        return out
    if "enum" in schema and value not in schema["enum"]:
        raise ConfigError(f"{key}: must be one of {schema['enum']}, got {value!r}")
    if kind == "string" and not isinstance(value, str):
        raise ConfigError(f"{key}: must be a string, got {value!r}")
    if kind == "boolean" and not isinstance(value, bool):
        raise ConfigError(f"{key}: must be true or false, got {value!r}")
    if kind == "integer" and not (isinstance(value, int) and not isinstance(value, bool)):
        raise ConfigError(f"{key}: must be an integer, got {value!r}")
    if kind == "number":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{key}: must be a finite number, got {value!r}")
        value = float(value)
    bounds = (
        ("minimum", lambda v, b: v >= b),
        ("maximum", lambda v, b: v <= b),
        ("exclusiveMinimum", lambda v, b: v > b),
        ("exclusiveMaximum", lambda v, b: v < b),
    )
    for word, ok in bounds:
        if word in schema and not ok(value, schema[word]):
            raise ConfigError(f"{key}: {value!r} violates {word} {schema[word]}")
    return value


def _number(text):
    """An environment variable's number as float (float("nan") and float("inf") parse: _check refuses
    them), else the text itself, which _check refuses as not a number."""
    try:
        return float(text)
    except ValueError:
        return text


def load(path):
    """Return (config with defaults, raw config dict). Raises ConfigError naming the key."""
    try:
        with open(path) as handle:
            raw = json.load(handle)
    except (OSError, json.JSONDecodeError) as err:
        raise ConfigError(f"scene config {path}: cannot read ({err})") from err
    if not isinstance(raw, dict):
        raise ConfigError(f"scene config {path}: must be a JSON object")
    refuse_non_finite(raw)  # every key, `name` and nested lists too, whatever the schema says of it
    with open(SCHEMA) as handle:
        schema = yaml.safe_load(handle)
    body = {k: v for k, v in raw.items() if k != "name"}
    cfg = _check(body, schema, "")
    bad = box_floor.problems(cfg.get("floor"), cfg["diameter_spread"])
    if bad:
        raise ConfigError("\n".join(bad))
    cfg["name"] = str(raw.get("name", os.path.splitext(os.path.basename(path))[0]))
    interval = os.environ.get("SCENE_PROGRESS_INTERVAL_S")
    if interval is not None:  # a print setting (yade.progress_interval_s): kept out of config_hash
        cfg["progress_interval_s"] = _check(
            _number(interval),
            schema["properties"]["progress_interval_s"],
            "yade.progress_interval_s (SCENE_PROGRESS_INTERVAL_S)",
        )
    return cfg, raw
