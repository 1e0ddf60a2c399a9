"""Each footing default is written once, in workflow/schemas/simulation.schema.yaml: no module of
the scene, the analysis, the workflow's scripts or the bench repeats one as a literal fallback, and
a shipped config that leaves a key out runs the schema's value. The study's protocol is the
schema's default, so the paper config and the default config run the same Case 2 physics."""

import json
import re

import yaml

from granular.checkout import yade_module
from granular.config_files import load as load_config
from granular.scene import Footing, loading_defaults
from workflow_util import REPO

SCHEMA = yaml.safe_load((REPO / "workflow" / "schemas" / "simulation.schema.yaml").read_text())
LOADING = SCHEMA["properties"]["loading"]["properties"]
CODE = [p for folder in ("src", "yade", "workflow/scripts", "bench") for p in sorted((REPO / folder).rglob("*.py"))]


def test_no_module_repeats_a_footing_default():
    keys = [k for k, spec in LOADING.items() if "default" in spec]
    assert {"approach", "push_speed", "after_first_reach"} <= set(keys)
    found = []
    for path in CODE:
        text = path.read_text()
        for key in keys:
            # a literal fallback (.get("push_speed", 0.05)) or a module constant DEFAULT_PUSH_SPEED
            if re.search(rf"""\.get\(\s*["']{key}["']\s*,""", text) or re.search(
                rf"^DEFAULT_{key.upper()}\b", text, re.M
            ):
                found.append(f"{path.relative_to(REPO)}: {key}")
    assert not found, found


def test_the_scene_model_takes_the_schemas_defaults():
    assert loading_defaults() == {k: s["default"] for k, s in LOADING.items() if "default" in s}
    bare = Footing.from_loading({"footing_width": 0.045, "surface_load": 44400.0, "friction_deg": 30.0})
    assert bare.approach == LOADING["approach"]["default"] == "until_force"  # the study's protocol
    assert bare.push_speed == LOADING["push_speed"]["default"]
    assert bare.after_first_reach == LOADING["after_first_reach"]["default"] == "stop"


def validated(name, scene):
    """The scene's simulation block as YADE reads it (yade/scene_config.py: defaults filled)."""
    config = load_config(REPO / "config" / name)
    checker = yade_module("scene_config")
    with open(checker.SCHEMA) as handle:
        schema = yaml.safe_load(handle)
    return checker._check(json.loads(json.dumps(config["scenes"][scene]["simulation"])), schema, "")


def test_the_paper_config_runs_the_default_configs_case2():
    paper, default = validated("paper.yaml", "case2"), validated("config.yaml", "case2")
    assert paper == default
    assert paper["loading"]["approach"] == "until_force" and paper["loading"]["after_first_reach"] == "hold"


def test_the_paper_configs_plan_writes_until_force_case2_scenes(tmp_path):
    """The workflow itself, on config/paper.yaml: the Case 2 scene JSON its plan hands to YADE
    (rule scene_config, the one job run here) is the study's protocol, and the same physics as the
    default config's, every default filled in."""
    from workflow_util import snakemake

    for name, study in (("paper.yaml", "paper"), ("config.yaml", "default")):
        snakemake(tmp_path, f"results/{study}/case2/scene.json", configfile=REPO / "config" / name, timeout=300)
    paper = json.loads((tmp_path / "results" / "paper" / "case2" / "scene.json").read_text())
    default = json.loads((tmp_path / "results" / "default" / "case2" / "scene.json").read_text())
    assert paper["loading"]["approach"] == "until_force" and paper["loading"]["after_first_reach"] == "hold"
    assert paper == default
