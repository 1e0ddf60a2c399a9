"""A config file as the workflow reads it: a scene may start `from:` one of the shared scenes in
config/shared/ and change only what differs. Two files hold them: study_scenes.yaml, the study's
geometry, grains, footing and control points, written there once for every config that runs them at
the study's size (the default, paper, footing, protocol and bench configs); and small_scenes.yaml,
the same scenes at a size that runs in seconds (the smoke, adaptive, stability and knob configs and
the tests). A small scene itself starts `from:` the study's, so the grain constants are written once.

Expansion is a deep merge of the scene onto its block (granular.config_merge): mappings merge key
by key, any other value (numbers, strings, lists such as a point's coordinates) replaces the
block's, and `null` removes the block's key (a push scene drops the stopped footing's
`after_first_reach`). The expanded config is what the schemas validate and what every run records
(scene.json): a scene written out in full and the same scene written `from:` a block run the same
packings. Standard library + PyYAML."""

import copy
from pathlib import Path

import yaml

from granular.checkout import (
    SHARED_SCENES as LIBRARY,
)  # in this order: a block may start `from:` one of an earlier file
from granular.config_merge import SceneBlockError, deep_merge

FROM = "from"

__all__ = ["LIBRARY", "SceneBlockError", "deep_merge", "expand_scenes", "library", "load"]


def _from_block(scene, blocks, files, where):
    """The scene's block merged with the scene's own keys."""
    block = scene[FROM]
    if block not in blocks:
        raise SceneBlockError(f"{where}.from: {block!r} is not a scene of {files} ({', '.join(blocks)})")
    own = {k: v for k, v in scene.items() if k != FROM}
    return deep_merge(blocks[block], own, where)


def _names(paths):
    """The files' names, for an error: study_scenes.yaml or small_scenes.yaml."""
    return " or ".join(Path(p).name for p in paths)


def library(paths=LIBRARY):
    """name → scene block of the shared scenes (each file's `scenes:`), every `from:` expanded."""
    blocks, home = {}, {}
    for index, path in enumerate(paths):
        for name, block in yaml.safe_load(Path(path).read_text())["scenes"].items():
            where = f"{Path(path).name}: scenes.{name}"
            if name in blocks:
                raise SceneBlockError(f"{where}: {home[name]} has a scene of that name")
            blocks[name] = _from_block(block, blocks, _names(paths[: index + 1]), where) if FROM in block else block
            home[name] = Path(path).name
    return blocks


def expand_scenes(config, paths=LIBRARY):
    """The config with every `from:` scene replaced by its block merged with the scene's own keys
    (a new dict; the config is not changed). Errors name the scene's key."""
    scenes = config.get("scenes")
    if not isinstance(scenes, dict) or not any(isinstance(s, dict) and FROM in s for s in scenes.values()):
        return copy.deepcopy(config)
    blocks = library(paths)
    out = copy.deepcopy(config)
    for name, scene in scenes.items():
        if isinstance(scene, dict) and FROM in scene:
            out["scenes"][name] = _from_block(scene, blocks, _names(paths), f"scenes.{name}")
    return out


def load(path, library_paths=LIBRARY):
    """A config file read and expanded (for tools and benches that read a config without Snakemake)."""
    return expand_scenes(yaml.safe_load(Path(path).read_text()), library_paths)
