"""The config checks of the package (granular.config_validation, granular.config_checks) on the
smoke config with one change, without Snakemake: the same cases and messages tests/test_config.py
meets through a dry run (workflow/rules/checks.smk only calls these), here in the quick tier."""

import copy
import re

import pytest
from snakemake.exceptions import WorkflowError

from granular.config_checks import check_config, check_protocol_study
from granular.config_validation import ConfigError, validated_config
from test_config import BAD_VALUES, NON_FINITE, NON_FINITE_CASES, WRONG_BUT_VALID, _set, spelt
from workflow_util import REPO, smoke_config

SCHEMAS = REPO / "workflow" / "schemas"
pytestmark = pytest.mark.quick


def checked(config):
    """What checks.smk does with a config: validated, then checked; the validated config."""
    cfg = validated_config(config, SCHEMAS)
    check_config(cfg)
    return cfg


def refusal(config):
    with pytest.raises((ConfigError, WorkflowError)) as err:
        checked(config)
    return str(err.value)


def test_the_smoke_config_passes_with_its_defaults_filled_and_print_settings_out():
    config = smoke_config()
    config["scenes"]["case1"]["simulation"]["progress_interval_s"] = 2.0
    assert "scenes.case1.simulation.progress_interval_s: a print setting" in refusal(config)
    cfg = checked(smoke_config())
    assert cfg["scenes"]["case2"]["simulation"]["loading"]["max_time"] > 0  # a schema default, filled
    assert all("progress_interval_s" not in s["simulation"] for s in cfg["scenes"].values())
    assert cfg["analysis"]["application"]["scene"] in cfg["scenes"]


def test_a_from_scene_is_expanded_and_an_unknown_block_named():
    config = {"study": "s", "scenes": {"c1": {"from": "small_case1", "seeds": {"first": 1, "count": 1}}}}
    config["analysis"] = {"application": {"scene": "c1"}}
    assert checked(config)["scenes"]["c1"]["simulation"]["n_particles"] == 300
    config["scenes"]["c1"]["from"] = "case3"
    assert refusal(config).startswith("Error validating config file: scenes.c1.from: 'case3' is not a scene of")


@pytest.mark.parametrize("keys,value,named", BAD_VALUES, ids=[b[2] for b in BAD_VALUES])
def test_a_bad_value_is_named(keys, value, named):
    config = smoke_config()
    node = config
    for key in keys[:-1]:
        node = node.setdefault(key, {})
    node[keys[-1]] = value
    message = refusal(config)
    assert "Error validating config file" in message and named in message, message


@pytest.mark.parametrize("keys,text", NON_FINITE_CASES, ids=[f"{spelt(k)}={t}" for k, t in NON_FINITE_CASES])
def test_a_non_finite_number_is_named_before_the_schemas(keys, text):
    config = smoke_config()
    _set(config, keys, NON_FINITE[text])
    message = refusal(config)
    assert f"Error validating config file: {spelt(keys)}: {NON_FINITE[text]!r} is not a finite number" in message


@pytest.mark.parametrize("change,named", [w[1:] for w in WRONG_BUT_VALID], ids=[w[0] for w in WRONG_BUT_VALID])
def test_valid_but_wrong_input_is_named(change, named):
    config = smoke_config()
    change(config)
    message = refusal(config)
    assert named + ":" in message, message
    assert "Error validating config file" not in message  # the schema did accept it


def test_a_stiffness_whose_steps_cannot_finish_is_refused():
    config = smoke_config()
    config["scenes"]["case2"]["simulation"]["young_modulus"] = 1e300
    found = re.search(
        r"^scenes\.case2\.simulation\.young_modulus: 1e\+300 Pa gives a time step of ~(\S+) s .* the cap "
        r"simulation\.deposition\.max_time = 10 s is ~(\S+) estimated steps, more than 1e\+09",
        refusal(config),
    )
    assert found and float(found.group(1)) < 1e-140 and float(found.group(2)) > 1e140


@pytest.mark.parametrize(("scene", "stage"), [("case1", "footing"), ("case2", "deposition")])
def test_a_snapshot_stage_the_scene_does_not_run_is_refused(scene, stage):
    config = smoke_config()
    config["scenes"][scene]["snapshots"] = {"seeds": [1], stage: {"frames": 20}}
    assert refusal(config).startswith(f"scenes.{scene}.snapshots.{stage}: ")


def test_a_target_is_checked_against_its_scene():
    config = smoke_config()
    config["scenes"]["case1"]["target"] = {"relative_se": 0.1, "max_count": 2, "points": ["O"]}
    assert refusal(config) == "scenes.case1.target.max_count: 2 is below the first batch (seeds.count = 3)"
    config["scenes"]["case1"]["target"] = {"relative_se": 0.1, "max_count": 8, "points": ["Q"]}
    assert refusal(config).startswith("scenes.case1.target.points: 'Q' is not a control point of scene 'case1'")


def test_points_near_the_limits_are_accepted():
    config = smoke_config()
    _set(config, ("scenes", "case1", "measurement", "control_volume"), 0.1196**2)
    _set(config, ("scenes", "packing", "measurement", "control_volume"), 0.043)
    _set(config, ("scenes", "case1", "measurement", "points", "O"), [0.059, 0.26])
    _set(config, ("scenes", "case2", "simulation", "loading", "footing_width"), 0.19)
    checked(config)


def test_the_protocol_study_needs_case2_scenes_of_one_deposition_and_seeds():
    cfg = checked(smoke_config())
    cfg["scenes"]["other"] = copy.deepcopy(cfg["scenes"]["case2"])
    depositions = {"case1": None, "case2": "a", "other": "a"}
    check_protocol_study(cfg, ["case2", "other"], depositions.get)
    check_protocol_study(cfg, [], depositions.get)
    cases = [
        (["case2", "missing"], depositions, "'missing' is not a scene of this config"),
        (["case2", "case1"], depositions, "'case1' has no footing (simulation.loading): not Case 2"),
        (["case2", "other"], dict(depositions, other="b"), "'other' and 'case2' do not share a deposition"),
    ]
    for names, ids, message in cases:
        with pytest.raises(ConfigError, match=re.escape(f"studies.protocols.scenes: {message}")):
            check_protocol_study(cfg, names, ids.get)
    cfg["scenes"]["other"]["seeds"] = {"first": 1, "count": 5}
    with pytest.raises(ConfigError, match=r"^studies\.protocols\.scenes: 'other' has other seeds than 'case2'$"):
        check_protocol_study(cfg, ["case2", "other"], depositions.get)
