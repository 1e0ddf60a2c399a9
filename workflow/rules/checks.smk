# Config checks, run when the workflow is read, before any job: the config expanded, validated
# against the schemas (which also fills their defaults, which every other file reads) and checked
# for values a schema accepts but that cannot describe a runnable study. The logic is the package's
# (granular.config_validation, granular.config_checks; tests/test_config_checks.py); each error names
# the key as the config file spells it (tests/test_config.py). The protocol study's check needs the
# deposition ids, so scenes.smk calls it once they are known.
from pathlib import Path

from snakemake.exceptions import WorkflowError

from granular import config_checks  # noqa: E402
from granular.config_validation import ConfigError, validated_config  # noqa: E402

SCHEMAS = Path(workflow.basedir) / "workflow" / "schemas"

try:
    _validated = validated_config(config, SCHEMAS)
    config_checks.check_config(_validated)
except ConfigError as err:
    raise WorkflowError(str(err)) from None
config.clear()
config.update(_validated)

SCENES = list(config["scenes"])
STUDY = config["study"]


# Called in scenes.smk, after the deposition ids (scene_deposition).
def check_protocol_study():
    try:
        config_checks.check_protocol_study(config, protocol_scenes(), scene_deposition)
    except ConfigError as err:
        raise WorkflowError(str(err)) from None
