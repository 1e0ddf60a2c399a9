"""A config as the workflow runs it: its `from:` scenes expanded (granular.config_files), no number
that is not finite, every block validated against its schema, which also fills the schemas'
defaults that every other file reads, and the print settings taken out of the scenes' physics.
workflow/rules/checks.smk calls `validated_config` when the workflow is read, before any job; each
error names the key as the config file spells it (tests/test_config.py) and is a ConfigError, which
checks.smk hands to Snakemake as its WorkflowError with the same message."""

import re

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from granular.checkout import yade_module
from granular.config_files import SceneBlockError, expand_scenes


class ConfigError(ValueError):
    """A config that cannot describe a runnable study; the message names the key."""


# Keys that moved: name the new place before the schema's generic "additional property" error.
MOVED_KEYS = {
    "stability_matrix": "studies.stability (true)",
    "protocol_study": "studies.protocols (with the same scenes list)",
}
# A scene's `simulation:` block is its physics and the run's identity: it is written to scene.json,
# which every simulate job reads and whose hash each run file records (config_hash). Print settings
# are not part of it: they live under `yade:` and reach YADE outside the scene config, so changing
# one reruns nothing. simulation.schema.yaml still gives YADE a default for these keys (YADE fills
# it for a scene config without them); the validation removes that default again.
PRINT_SETTINGS = ("progress_interval_s",)


def validate_naming_the_key(data, schema):
    """snakemake.utils.validate, with the first line of its error naming the key as the config file
    spells it (scenes.case1.target.relative_se: …); the schema's full message follows."""
    try:
        validate(data, str(schema))
    except WorkflowError as err:
        where = re.search(r"^On instance((?:\[[^\]]+\])+):", str(err), re.M)
        if where is None:
            raise
        key = ".".join(part.strip("'\"") for part in re.findall(r"\[([^\]]+)\]", where.group(1)))
        problem = re.search(r"^ValidationError: (.*)$", str(err), re.M)
        raise ConfigError(
            f"Error validating config file: {key}: {problem.group(1) if problem else 'invalid'}\n{err}"
        ) from None


def check_moved_keys(cfg):
    for old_key, new_key in MOVED_KEYS.items():
        if old_key in cfg:
            raise ConfigError(f"{old_key}: moved to {new_key}; the study roles are all under `studies:`")


def check_finite_numbers(cfg):
    """No .nan, .inf or -.inf anywhere in the config (every block, the anchors' blocks, list items
    such as a point's coordinates): YAML reads them as floats, NaN passes every bound of a schema
    (each comparison is false) and .inf every lower one, so neither the schemas nor the cross-field
    checks (granular.config_checks) would name them. The YADE side refuses them in a scene.json the
    same way (yade/scene_config.py, whose walk this is)."""
    scene_config = yade_module("scene_config")
    bad = [scene_config.not_finite(key, value) for key, value in scene_config.non_finite_numbers(cfg)]
    if bad:
        raise ConfigError("Error validating config file: " + "\n".join(bad))


def check_no_print_settings_in_scenes(scenes):
    for name, scene in scenes.items():
        for key in PRINT_SETTINGS:
            if key in scene["simulation"]:
                raise ConfigError(
                    f"scenes.{name}.simulation.{key}: a print setting, not part of the scene (it would "
                    f"make every packing rerun when changed); set yade.{key} instead"
                )


def validated_config(config, schemas):
    """The config the workflow runs (a new dict): expanded, checked for moved keys and non-finite
    numbers, validated against the schemas in the folder `schemas` (workflow/schemas/) with their
    defaults filled, and the print settings out of every scene's `simulation:`."""
    check_moved_keys(config)
    # A scene `from:` a shared one (config/shared/) is its block with the scene's own changes merged
    # in; everything below sees the expanded scenes only.
    try:
        cfg = expand_scenes(config)
    except SceneBlockError as err:
        raise ConfigError(f"Error validating config file: {err}") from None
    check_finite_numbers(cfg)
    # The whole config first (errors name the full key path), then each block against its own
    # schema: snakemake's validate fills `default:` values only through direct properties, not $ref.
    validate_naming_the_key(cfg, schemas / "config.schema.yaml")
    check_no_print_settings_in_scenes(cfg["scenes"])
    for scene in cfg["scenes"].values():
        validate(scene["simulation"], str(schemas / "simulation.schema.yaml"))
        validate(scene["measurement"], str(schemas / "measurement.schema.yaml"))
        for key in PRINT_SETTINGS:
            scene["simulation"].pop(key, None)
        if "target" in scene:
            validate(scene["target"], str(schemas / "target.schema.yaml"))
    validate(cfg.setdefault("analysis", {}), str(schemas / "analysis.schema.yaml"))
    return cfg
