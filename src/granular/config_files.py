"""A config file as the workflow reads it: a scene may start `from:` one of the study's scenes in
config/shared/study_scenes.yaml and change only what differs. The study's geometry, grains, footing and
control points are written there once, and every config that runs them at the study's size (the
default, paper, footing, protocol and bench configs) names the block and its own changes.

Expansion is a deep merge of the scene onto its block: mappings merge key by key, any other value
(numbers, strings, lists such as a point's coordinates) replaces the block's, and `null` removes
the block's key (a push scene drops the stopped footing's `after_first_reach`). The expanded config
is what the schemas validate and what every run records (scene.json): a scene written out in full
and the same scene written `from:` a block run the same packings. Standard library + PyYAML."""

import copy
from pathlib import Path

import yaml

from granular.checkout import STUDY_SCENES as LIBRARY

FROM = "from"


class SceneBlockError(ValueError):
    """A scene names a block the library does not have, or is not a mapping where one is merged."""


def deep_merge(base, change, where):
    out = copy.deepcopy(base)
    for key, value in change.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value, f"{where}.{key}")
        elif isinstance(value, dict) and key in out:
            raise SceneBlockError(f"{where}.{key}: a mapping where the block has {out[key]!r}")
        else:
            out[key] = copy.deepcopy(value)
    return out


def library(path=LIBRARY):
    """name → scene block of the study's scenes (config/shared/study_scenes.yaml `scenes:`)."""
    return yaml.safe_load(Path(path).read_text())["scenes"]


def expand_scenes(config, path=LIBRARY):
    """The config with every `from:` scene replaced by its block merged with the scene's own keys
    (a new dict; the config is not changed). Errors name the scene's key."""
    scenes = config.get("scenes")
    if not isinstance(scenes, dict) or not any(isinstance(s, dict) and FROM in s for s in scenes.values()):
        return copy.deepcopy(config)
    blocks = library(path)
    out = copy.deepcopy(config)
    for name, scene in scenes.items():
        if not isinstance(scene, dict) or FROM not in scene:
            continue
        block = scene[FROM]
        if block not in blocks:
            raise SceneBlockError(
                f"scenes.{name}.from: {block!r} is not a scene of {Path(path).name} ({', '.join(blocks)})"
            )
        own = {k: v for k, v in scene.items() if k != FROM}
        out["scenes"][name] = deep_merge(blocks[block], own, f"scenes.{name}")
    return out


def load(path, library_path=LIBRARY):
    """A config file read and expanded (for tools and benches that read a config without Snakemake)."""
    return expand_scenes(yaml.safe_load(Path(path).read_text()), library_path)
