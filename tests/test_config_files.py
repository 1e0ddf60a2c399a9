"""The study's scenes are written once (config/shared/study_scenes.yaml) and every config at the study's
size starts `from:` them (granular.config_files); the small configs start from the small scenes
(config/shared/small_scenes.yaml, tests/test_small_configs.py). The table below is what each shipped config's
Case 2 scenes change in the study's block, after the schemas have filled their defaults: a change
to a config's Case 2 physics, or to the block under every config, shows here as a failing row."""

import copy
import json

import pytest
import yaml
from snakemake.utils import validate

from granular.config_files import SceneBlockError, deep_merge, expand_scenes, library, load
from workflow_util import REPO, smoke_config, snakemake, write_config

SCHEMAS = REPO / "workflow" / "schemas"
STOP = {"loading.after_first_reach": "stop"}
SMALL = {"n_particles": 2250, "box_width": 0.45}  # the study's column height in 10 footing widths
LOAD_RAMP = {"loading.approach": "load", "loading.after_first_reach": "stop", "loading.switch_ke_ratio": 1e-4}
# config → Case 2 scene → {dotted key: value} where its filled blocks differ from the study's
DIFFERENCES = {
    "config/config.yaml": {"case2": {}},
    "config/paper.yaml": {"case2": {}},
    "config/footing.yaml": {"case2": STOP},
    "config/footing_fast.yaml": {"case2": LOAD_RAMP},  # ramp_time 0.5 s: the schema's
    "config/case2_protocols.yaml": {
        **{name: {**STOP, "loading.push_speed": v} for name, v in [("uf1", 0.01), ("uf2_5", 0.025), ("uf10", 0.1)]},
        **{name: {**STOP, "loading.push_speed": v} for name, v in [("uf20", 0.2), ("uf40", 0.4)]},
        "uf5": STOP,
        "uf5_rest": {"loading.after_first_reach": "rest"},
        "push_held": {"loading.approach": "push", "loading.after_first_reach": "stop"},
    },
    "bench/case2_fast_ramp025.yaml": {"case2": {**LOAD_RAMP, "loading.ramp_time": 0.25}},
    "bench/case2_soft5000.yaml": {"case2": {**LOAD_RAMP, "deposition.stiffness_factor": 0.03}},
    "bench/case2_soft5000_ramp025.yaml": {
        "case2": {**LOAD_RAMP, "loading.ramp_time": 0.25, "deposition.stiffness_factor": 0.03}
    },
    "bench/case2_levers.yaml": {
        "fast": {**SMALL, **LOAD_RAMP, "deposition.stiffness_factor": 0.03, "loading.ramp_time": 0.25},
        "fast_ramp05": {**SMALL, **LOAD_RAMP, "deposition.stiffness_factor": 0.03},
    },
    "bench/case2_reference.yaml": {
        "case2": {
            "n_particles": 2250,
            "box_width": 0.45,
            "deposition.start": "makecloud",
            "time_step.mode": "pwave",
            "equilibrium.check_interval": 1000,
            "loading.approach": "push",
            "loading.after_first_reach": "stop",
        }
    },
}


def filled(block, schema):
    block = copy.deepcopy(block)
    validate(block, str(SCHEMAS / f"{schema}.schema.yaml"))
    return block


def flat(block, prefix=""):
    out = {}
    for key, value in block.items():
        if isinstance(value, dict) and key != "points":
            out.update(flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def differences(scene, study):
    """{dotted key: the scene's value} where the scene's filled blocks differ from the study's."""
    out = {}
    for part, schema in (("simulation", "simulation"), ("measurement", "measurement")):
        mine, base = flat(filled(scene[part], schema)), flat(filled(study[part], schema))
        prefix = "" if part == "simulation" else "measurement."
        out.update({f"{prefix}{k}": mine.get(k) for k in sorted(set(mine) | set(base)) if mine.get(k) != base.get(k)})
    return out


def case2_scenes(path):
    scenes = load(REPO / path)["scenes"]
    return {name: s for name, s in scenes.items() if s["case"] == 2}


@pytest.mark.quick
@pytest.mark.parametrize("path", sorted(DIFFERENCES))
def test_each_configs_case2_differs_from_the_study_by_its_table(path):
    study = library()["case2"]
    got = {name: differences(scene, study) for name, scene in case2_scenes(path).items()}
    assert got == DIFFERENCES[path]


@pytest.mark.quick
def test_every_config_starts_from_the_shared_scenes():
    """No config copies a shared block again: every scene of config/*.yaml names `from:` (the study's
    scenes, or the small ones, config/shared/small_scenes.yaml), every bench Case 2 scene at the
    study's N and L (or its footing and points) or with the small scenes' footing does too, and the
    tables list every config that does (here, and tests/test_small_configs.py)."""
    from test_small_configs import DIFFERENCES as SMALL_DIFFERENCES

    blocks = library()
    study, small = flat(blocks["case2"]["simulation"]), flat(blocks["small_case2"]["simulation"])
    small_footing = {k: small[k] for k in ("n_particles", "loading.footing_width", "loading.surface_load")}
    copied, listed = [], set()
    for path in sorted([*(REPO / "config").glob("*.yaml"), *(REPO / "bench").glob("*.yaml")]):
        rel = str(path.relative_to(REPO))
        raw = yaml.safe_load(path.read_text())
        if not isinstance(raw.get("scenes"), dict):
            continue
        for name, scene in raw["scenes"].items():
            if "from" in scene:
                listed.add(rel)
                continue
            sim = flat(load(path)["scenes"][name].get("simulation", {}))
            same_footing = sim.get("loading.footing_width") == study["loading.footing_width"]
            same_size = sim.get("n_particles") == study["n_particles"] and sim.get("box_width") == study["box_width"]
            studys = scene.get("case") == 2 and (same_size or (same_footing and sim.get("n_particles", 0) >= 2000))
            if rel.startswith("config/") or studys or small_footing.items() <= sim.items():
                copied.append(f"{rel}: scenes.{name}")
    assert not copied, copied
    tables = set(DIFFERENCES) | {f"config/{name}" for name in SMALL_DIFFERENCES}
    assert listed == tables, listed ^ tables


@pytest.mark.quick
def test_the_merge_replaces_values_merges_mappings_and_null_removes():
    base = {"a": 1, "m": {"x": 1, "y": [1, 2]}, "gone": 3}
    assert deep_merge(base, {"m": {"y": [3]}, "gone": None, "new": {"k": 1}}, "s") == {
        "a": 1,
        "m": {"x": 1, "y": [3]},
        "new": {"k": 1},
    }
    assert base == {"a": 1, "m": {"x": 1, "y": [1, 2]}, "gone": 3}  # not changed
    with pytest.raises(SceneBlockError, match=r"s\.a: a mapping where the block has 1"):
        deep_merge(base, {"a": {"x": 1}}, "s")
    with pytest.raises(
        SceneBlockError,
        match=r"scenes\.c2\.from: 'case3' is not a scene of study_scenes\.yaml or small_scenes\.yaml \(",
    ):
        expand_scenes({"scenes": {"c2": {"from": "case3"}}})


@pytest.mark.quick
def test_a_shared_scene_may_start_from_an_earlier_one_but_not_take_its_name(tmp_path):
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text("scenes: {base: {case: 1, simulation: {n_particles: 10, deposition: {friction_deg: 30.0}}}}")
    second.write_text("scenes: {small: {from: base, simulation: {n_particles: 5, deposition: null}}}")
    assert library((first, second))["small"] == {"case": 1, "simulation": {"n_particles": 5}}
    second.write_text("scenes: {base: {case: 2}}")
    with pytest.raises(SceneBlockError, match=r"^b\.yaml: scenes\.base: a\.yaml has a scene of that name$"):
        library((first, second))
    second.write_text("scenes: {small: {from: later}, later: {case: 1}}")
    with pytest.raises(
        SceneBlockError, match=r"^b\.yaml: scenes\.small\.from: 'later' is not a scene of a\.yaml or b\.yaml \(base\)$"
    ):
        library((first, second))


@pytest.mark.slow
def test_a_scene_from_an_unknown_block_is_refused_before_any_job(tmp_path):
    config = smoke_config()
    name = next(iter(config["scenes"]))
    config["scenes"][name]["from"] = "case3"
    result = snakemake(tmp_path, "-n", configfile=write_config(tmp_path / "bad.yaml", config), check=False)
    assert result.returncode != 0
    assert f"scenes.{name}.from: 'case3' is not a scene of study_scenes.yaml" in result.stdout + result.stderr


@pytest.mark.slow
def test_a_from_scene_runs_what_its_expansion_says(tmp_path):
    """The workflow hands YADE the expanded block: the scene.json of a `from:` scene is the block
    with the scene's change merged in (here the default's Case 2 with the stopped footing)."""
    config = yaml.safe_load((REPO / "config" / "footing.yaml").read_text())
    path = write_config(tmp_path / "footing.yaml", config)
    snakemake(tmp_path, "--until", "scene_config", configfile=path)
    (scene_json,) = tmp_path.glob("results/*/case2/scene.json")
    written = json.loads(scene_json.read_text())
    want = load(REPO / "config" / "footing.yaml")["scenes"]["case2"]["simulation"]
    assert written["loading"]["after_first_reach"] == "stop"
    assert flat(want).items() <= flat(written).items()
