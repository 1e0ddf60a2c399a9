"""Every config dry-runs and lints; a bad value stops the run before any job, naming the key."""

import json
import math
import re
from collections import Counter

import pytest

from granular.checkout import yade_module
from workflow_util import REPO, dry_run_jobs, job_counts, smoke_config, snakemake, write_config

CONFIGS = sorted(p.name for p in (REPO / "config").glob("*.yaml"))
# The software of every rule is Debian's YADE + the pinned .venv (ENVIRONMENT.md), not conda or a
# container; that is the one lint we accept.
ACCEPTED_LINTS = {"Specify a conda environment or container for each rule."}


# The seeds each scene must get, written out for the two configs users run (the study's M = 1812
# and 5324 and the one packing sample; the workstation default); every config is also checked
# against its own YAML's seed counts.
SEEDS = {
    "paper.yaml": {"case1": 1812, "case2": 5324, "packing": 1},
    "config.yaml": {"case1": 16, "case2": 8, "packing": 1},
}


def seeds_in_yaml(name):
    import yaml

    scenes = yaml.safe_load((REPO / "config" / name).read_text())["scenes"]
    return {scene: range(s["seeds"]["first"], s["seeds"]["first"] + s["seeds"]["count"]) for scene, s in scenes.items()}


SIMULATE = ("simulate", "simulate_snapshots")


def check_planned_jobs(output, name):
    """One simulate and one extract job per (scene, seed) of the config, exactly those seeds, one
    gather per scene, one report's worth of study jobs; returns the simulate jobs."""
    counts, jobs = job_counts(output), dry_run_jobs(output)
    seeds = seeds_in_yaml(name)
    if name in SEEDS:
        assert {scene: len(r) for scene, r in seeds.items()} == SEEDS[name]
    total = sum(len(r) for r in seeds.values())
    # a seed that takes snapshots (scenes.<scene>.snapshots) runs as simulate_snapshots instead
    assert counts["simulate"] + counts.get("simulate_snapshots", 0) == counts["extract"] == total, counts
    assert counts["gather"] == counts["scene_config"] == len(seeds), counts
    assert counts["summary"] == counts["all"] == 1, counts
    simulate = [j for j in jobs if j["rule"] in SIMULATE]
    assert len(simulate) == total
    for rules in (SIMULATE, ("extract",)):
        planned = Counter((j["wildcards"]["scene"], int(j["wildcards"]["seed"])) for j in jobs if j["rule"] in rules)
        assert planned == Counter((scene, seed) for scene, r in seeds.items() for seed in r), rules
    return simulate


@pytest.mark.parametrize("name", CONFIGS)
def test_config_dry_run_plans_one_job_per_seed(tmp_path, name):
    result = snakemake(tmp_path, "-n", configfile=REPO / "config" / name)
    check_planned_jobs(result.stdout, name)


@pytest.mark.parametrize("name", ["paper.yaml", "config.yaml"])
def test_slurm_profile_dry_run_plans_the_same_jobs_with_the_scenes_limits(tmp_path, name):
    """The login node's dry run through profiles/slurm (no scheduler needed: a dry run submits and
    polls nothing) plans the same jobs, and each simulate job asks SLURM for its scene's
    runtime_minutes and mem_mb (else yade:'s)."""
    import yaml

    result = snakemake(tmp_path, "-n", "--profile", str(REPO / "profiles" / "slurm"), configfile=REPO / "config" / name)
    assert f"Using profile {REPO / 'profiles' / 'slurm'} " in result.stdout + result.stderr
    simulate = check_planned_jobs(result.stdout, name)
    cfg = yaml.safe_load((REPO / "config" / name).read_text())
    for job in simulate:
        scene = cfg["scenes"][job["wildcards"]["scene"]]
        want_runtime = scene.get("runtime_minutes", cfg["yade"].get("runtime_minutes", 30))
        want_mem = scene.get("mem_mb", cfg["yade"].get("mem_mb", 1000))
        assert (int(job["resources"]["runtime"]), int(job["resources"]["mem_mb"])) == (want_runtime, want_mem), job


@pytest.mark.parametrize("name", CONFIGS)
def test_config_lints_clean(tmp_path, name):
    result = snakemake(tmp_path, "--lint", configfile=REPO / "config" / name, check=False)
    output = result.stdout + result.stderr
    blocks = re.split(r"^Lints for ", output, flags=re.M)[1:]
    # --lint exits 1 when it has findings: a failure must be findings (blocks), not a crash
    assert result.returncode == 0 or blocks, output[-3000:]
    lints = set()
    for block in blocks:  # each block lists its findings as "    * <finding>:"; none may go unread
        found = re.findall(r"^    \* (.+?):\s*$", block, re.M)
        assert found, block[:2000]
        lints.update(found)
    assert lints <= ACCEPTED_LINTS, lints


BAD_VALUES = [
    (("study",), "../default", "study"),
    (("scenes", "case1", "simulation", "young_modulus"), "1e10 Pa", "young_modulus"),
    (("scenes", "case1", "simulation", "n_particles"), 0, "n_particles"),
    (("scenes", "case1", "seeds", "count"), -3, "count"),
    (("scenes", "case1", "measurement", "control_volume"), 0.0, "control_volume"),
    (("scenes", "case2", "simulation", "loading", "footing_width"), "wide", "footing_width"),
    (("scenes", "case2", "simulation", "deposition", "friction_deg"), 95.0, "friction_deg"),
    (("scenes", "case1", "simulation", "youngs_modulus"), 1e10, "youngs_modulus"),
    (("vtk", "seeds"), "all", "seeds"),
    (("scenes", "case2", "snapshots", "footing", "frames"), 1, "frames"),
    (("scenes", "case2", "snapshots", "footing"), {"frames": 20, "every_steps": 100}, "footing"),
    (("scenes", "case2", "snapshots", "seeds"), "first", "seeds"),
]


@pytest.mark.parametrize("keys,value,named", BAD_VALUES, ids=[b[2] for b in BAD_VALUES])
def test_bad_value_is_named_before_any_job(tmp_path, keys, value, named):
    config = smoke_config()
    node = config
    for key in keys[:-1]:
        node = node.setdefault(key, {})
    node[keys[-1]] = value
    result = snakemake(tmp_path, configfile=write_config(tmp_path / "bad.yaml", config), check=False)
    assert result.returncode != 0
    message = result.stdout + result.stderr
    assert "Error validating config file" in message and named in message, message[-3000:]
    assert not (tmp_path / "results").exists()  # nothing ran


def test_a_stiffness_whose_steps_cannot_finish_is_refused_before_any_job(tmp_path):
    """Young's modulus 1e300 passes the schema, but its time step (~1e-152 s) makes a stage's cap on
    simulated time ~1e150 steps: refused when the workflow is read, naming the key and the estimate
    (granular.config_checks.check_steps_can_finish: a stiffness that never finishes)."""
    config = smoke_config()
    config["scenes"]["case2"]["simulation"]["young_modulus"] = 1e300
    result = snakemake(tmp_path, configfile=write_config(tmp_path / "stiff.yaml", config), check=False)
    assert result.returncode != 0
    message = result.stdout + result.stderr
    found = re.search(
        r"scenes\.case2\.simulation\.young_modulus: 1e\+300 Pa gives a time step of ~(\S+) s .* the cap "
        r"simulation\.deposition\.max_time = 10 s is ~(\S+) estimated steps, more than 1e\+09",
        message,
    )
    assert found, message[-3000:]
    assert float(found.group(1)) < 1e-140 and float(found.group(2)) > 1e140
    assert not (tmp_path / "results").exists()  # nothing ran


@pytest.mark.parametrize(
    ("scene", "stage"), [("case1", "footing"), ("case2", "deposition")], ids=["case1-footing", "case2-deposition"]
)
def test_a_snapshot_stage_the_scene_does_not_run_is_refused(tmp_path, scene, stage):
    """Case 1 has no footing; a Case 2 deposition is the deposit job its scenes share (yade/snapshots.py)."""
    config = smoke_config()
    config["scenes"][scene]["snapshots"] = {"seeds": [1], stage: {"frames": 20}}
    result = snakemake(tmp_path, "-n", configfile=write_config(tmp_path / "bad.yaml", config), check=False)
    assert result.returncode != 0
    assert f"scenes.{scene}.snapshots.{stage}" in result.stdout + result.stderr
    assert not (tmp_path / "results").exists()


# Non-finite numbers (a config with .nan or .inf must not pass validation): YAML reads .nan, .inf
# and -.inf as floats, NaN passes every bound of a schema and .inf every lower one, so the schemas
# alone planned a study with young_modulus .nan.
NON_FINITE = {".nan": math.nan, ".inf": math.inf, "-.inf": -math.inf}
NON_FINITE_KEYS = [
    ("scenes", "case1", "simulation", "young_modulus"),  # a grain key
    ("scenes", "case2", "simulation", "loading", "surface_load"),
    ("scenes", "case1", "measurement", "control_volume"),  # was refused by the control volume's cross-field check
    ("scenes", "case2", "measurement", "points", "A", 1),  # a point's h
    ("yade", "progress_interval_s"),
]


def spelt(keys):
    """The key as the config check names it: scenes.case2.measurement.points.A[1]."""
    return "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in keys).lstrip(".")


NON_FINITE_CASES = [(keys, text) for keys in NON_FINITE_KEYS for text in NON_FINITE] + [
    # the box width .nan: refused by a cross-field check about the points (x = 0.0 m is outside the box)
    (("scenes", "case1", "simulation", "box_width"), ".nan"),
]


@pytest.mark.parametrize("keys,text", NON_FINITE_CASES, ids=[f"{spelt(k)}={t}" for k, t in NON_FINITE_CASES])
def test_a_non_finite_number_is_named_before_any_job(tmp_path, keys, text):
    """The smoke config with one number made .nan, .inf or -.inf is refused by the config check
    (granular.config_validation) before the schemas and the cross-field checks, naming the full key and
    the value, and nothing runs."""
    config = smoke_config()
    _set(config, keys, NON_FINITE[text])
    configfile = write_config(tmp_path / "bad.yaml", config)
    assert f" {text}" in configfile.read_text()  # the YAML spelling a user writes
    result = snakemake(tmp_path, configfile=configfile, check=False)
    message = result.stdout + result.stderr
    assert result.returncode != 0, message[-3000:]
    value = repr(NON_FINITE[text])  # nan, inf, -inf
    assert f"Error validating config file: {spelt(keys)}: {value} is not a finite number" in message, message[-3000:]
    assert "outside the box" not in message and "is a square of side" not in message  # not a cross-field check
    assert not (tmp_path / "results").exists()


def test_every_non_finite_number_of_a_config_is_named_anchors_too(tmp_path):
    """A .nan in a YAML anchor's block reaches every scene that merges it: the one refusal lists the
    anchor's key and each scene's, and the analysis and studies blocks' values too."""
    configfile = tmp_path / "bad.yaml"
    text = (REPO / "config" / "smoke.yaml").read_text()
    assert text.count("region_half_width: 0.06") == 1 and text.count("*response") == 3  # one anchor, three scenes
    text = text.replace("region_half_width: 0.06", "region_half_width: .nan")
    configfile.write_text(text + "analysis: {level: .inf}\nstudies: {stability: -.inf}\n")
    result = snakemake(tmp_path, configfile=configfile, check=False)
    message = result.stdout + result.stderr
    assert result.returncode != 0, message[-3000:]
    scenes = [f"scenes.{name}.measurement.response" for name in ("case1", "case2", "packing")]
    for key in ("response_defaults", *scenes):
        assert f"{key}.region_half_width: nan is not a finite number" in message, message[-3000:]
    assert "analysis.level: inf is not a finite number" in message, message[-3000:]
    assert "studies.stability: -inf is not a finite number" in message, message[-3000:]
    assert not (tmp_path / "results").exists()


# The same numbers through the YADE side's own check (yade/scene_config.py): a scene.json can be
# written by hand, and Python's json writes and reads NaN, Infinity and -Infinity (and 1e999 is inf).
YADE_NON_FINITE_KEYS = [
    ("young_modulus",),  # a grain key
    ("n_particles",),  # an integer key
    ("deposition", "friction_deg"),
    ("loading", "surface_load"),
    ("progress_interval_s",),  # a yade: key, where a hand-written scene config has it
]


def scene_json(path, simulation):
    path.write_text(json.dumps(simulation))  # NaN, Infinity, -Infinity
    return path


@pytest.mark.quick
@pytest.mark.parametrize("keys", YADE_NON_FINITE_KEYS, ids=".".join)
@pytest.mark.parametrize("text", NON_FINITE)
def test_yade_refuses_a_non_finite_number_in_a_scene_config_naming_the_key(tmp_path, keys, text):
    scene_config = yade_module("scene_config")
    simulation = dict(smoke_config()["scenes"]["case2"]["simulation"], name="case2")
    scene_config.load(scene_json(tmp_path / "good.json", simulation))  # as the workflow writes it: runnable
    _set(simulation, keys, NON_FINITE[text])
    path = scene_json(tmp_path / "scene.json", simulation)
    assert {".nan": "NaN", ".inf": "Infinity", "-.inf": "-Infinity"}[text] in path.read_text()
    with pytest.raises(scene_config.ConfigError) as err:
        scene_config.load(path)
    assert str(err.value) == f"{'.'.join(keys)}: {NON_FINITE[text]!r} is not a finite number"


@pytest.mark.quick
@pytest.mark.parametrize("text", NON_FINITE)
def test_yade_refuses_a_non_finite_progress_interval_and_a_list_item_naming_the_key(tmp_path, monkeypatch, text):
    """The yade: key that reaches YADE outside the scene config (SCENE_PROGRESS_INTERVAL_S, from
    yade.progress_interval_s), a list's item (a point's coordinates pasted into a scene config by hand:
    named before its unknown key) and a number too large for a float (1e999) are refused too."""
    scene_config = yade_module("scene_config")
    simulation = dict(smoke_config()["scenes"]["case1"]["simulation"], name="case1")
    good = scene_json(tmp_path / "good.json", simulation)
    monkeypatch.setenv("SCENE_PROGRESS_INTERVAL_S", text.replace(".", ""))  # nan, inf, -inf
    with pytest.raises(
        scene_config.ConfigError, match=r"^yade\.progress_interval_s .*: (nan|inf|-inf) is not a finite"
    ):
        scene_config.load(good)
    monkeypatch.setenv("SCENE_PROGRESS_INTERVAL_S", "2.0")
    assert scene_config.load(good)[0]["progress_interval_s"] == 2.0
    pasted = scene_json(tmp_path / "points.json", dict(simulation, points={"O": [0.0, NON_FINITE[text]]}))
    with pytest.raises(scene_config.ConfigError, match=r"^points\.O\[1\]: (nan|inf|-inf) is not a finite number$"):
        scene_config.load(pasted)
    huge = tmp_path / "huge.json"
    huge.write_text(good.read_text().replace('"box_width": 0.12', '"box_width": 1e999'))
    with pytest.raises(scene_config.ConfigError, match=r"^box_width: inf is not a finite number$"):
        scene_config.load(huge)


def test_a_config_without_a_study_is_refused_naming_the_key(tmp_path):
    config = smoke_config()
    del config["study"]
    result = snakemake(tmp_path, configfile=write_config(tmp_path / "bad.yaml", config), check=False)
    message = result.stdout + result.stderr
    assert result.returncode != 0
    assert "Error validating config file" in message and "'study' is a required property" in message, message[-3000:]
    assert not (tmp_path / "results").exists()


@pytest.mark.quick
def test_every_config_names_its_own_study():
    import yaml

    studies = {name: yaml.safe_load((REPO / "config" / name).read_text())["study"] for name in CONFIGS}
    assert len(set(studies.values())) == len(studies), studies  # no two configs share a folder
    assert studies["config.yaml"] == "default" and studies["smoke.yaml"] == "smoke"


def _set(config, keys, value):
    node = config
    for key in keys[:-1]:
        node = node[key]
    node[keys[-1]] = value


def _case2_without_loading(config):
    del config["scenes"]["case2"]["simulation"]["loading"]


def _case1_with_loading(config):
    config["scenes"]["case1"]["simulation"]["loading"] = dict(config["scenes"]["case2"]["simulation"]["loading"])


# smoke's case1: N = 200, D = 0.01 m, L = 0.12 m: H_max = 200·π·0.005²·(1 + 0.05²/3)/(0.12·0.5) = 0.262 m
WRONG_BUT_VALID = [
    ("case2 without loading", _case2_without_loading, "scenes.case2.simulation.loading"),
    ("case1 with loading", _case1_with_loading, "scenes.case1.simulation.loading"),
    (
        "point outside the box",
        lambda c: _set(c, ("scenes", "case1", "measurement", "points", "O"), [0.06, 0.05]),
        "scenes.case1.measurement.points.O",
    ),
    (
        "point below the floor",
        lambda c: _set(c, ("scenes", "case1", "measurement", "points", "O"), [0.0, -0.01]),
        "scenes.case1.measurement.points.O",
    ),
    (
        "point above any surface",
        lambda c: _set(c, ("scenes", "case1", "measurement", "points", "O"), [0.0, 0.27]),
        "scenes.case1.measurement.points.O",
    ),
    (
        "mirror point outside the box",
        lambda c: _set(c, ("scenes", "case2", "measurement", "points", "A"), [-0.1, 0.05]),
        "scenes.case2.measurement.points.A",
    ),
    (
        "footing wider than the box",
        lambda c: _set(c, ("scenes", "case2", "simulation", "loading", "footing_width"), 0.2),
        "scenes.case2.simulation.loading.footing_width",
    ),
    (
        "packing sample point missing",
        lambda c: _set(c, ("scenes", "packing", "measurement", "packing_sample", "point"), "Q"),
        "scenes.packing.measurement.packing_sample.point",
    ),
    (
        "application scene missing",
        lambda c: _set(c, ("analysis",), {"application": {"scene": "case3"}}),
        "analysis.application.scene",
    ),
    (
        "application point missing",
        lambda c: _set(c, ("analysis",), {"application": {"scene": "case2", "point": "B"}}),
        "analysis.application.point",
    ),
    (
        "knob study default not among its scenes",
        lambda c: _set(c, ("studies",), {"knobs": {"default": "case2", "scenes": ["case1", "packing"]}}),
        "studies.knobs.default",
    ),
    (
        "knob study scene missing",
        lambda c: _set(c, ("studies",), {"knobs": {"default": "case1", "scenes": ["case1", "case9"]}}),
        "studies.knobs.scenes",
    ),
    ("a study role under its old key", lambda c: _set(c, ("stability_matrix",), True), "stability_matrix"),
    # a rough floor whose start lies inside its row of disks (1.0 D + 0.3 D tall), or whose gaps let grains through
    (
        "rough floor's start inside its row",
        lambda c: _set(c, ("scenes", "case1", "simulation", "floor"), {"kind": "rough", "start_lift": 1.0}),
        "scenes.case1.simulation.floor.start_lift",
    ),
    (
        "rough floor's gaps wider than a grain",
        lambda c: (
            _set(c, ("scenes", "case1", "simulation", "floor"), {"kind": "rough", "max_gap": 0.9}),
            _set(c, ("scenes", "case1", "simulation", "diameter_spread"), 0.2),  # the smallest grain 0.8 D
        ),
        "scenes.case1.simulation.floor.max_gap",
    ),
    # a control volume whose square does not fit: V^c = 1 m² (a square 1 m wide) in case1's 0.12 m box
    (
        "control volume wider than the box",
        lambda c: _set(c, ("scenes", "case1", "measurement", "control_volume"), 1.0),
        "scenes.case1.measurement.control_volume",
    ),
    # packing: N = 400 in a 0.3 m box, H_max = 0.2096 m; 0.05 m² is 0.224 m wide, narrower than the box
    (
        "control volume taller than any packing",
        lambda c: _set(c, ("scenes", "packing", "measurement", "control_volume"), 0.05),
        "scenes.packing.measurement.control_volume",
    ),
]


@pytest.mark.parametrize("change,named", [w[1:] for w in WRONG_BUT_VALID], ids=[w[0] for w in WRONG_BUT_VALID])
def test_valid_but_wrong_input_is_named_before_any_job(tmp_path, change, named):
    """Each passes the schema (the smoke config with one change) but cannot be run: the dry run stops
    at start with an error that names the key (granular.config_checks)."""
    config = smoke_config()
    change(config)
    result = snakemake(tmp_path, "-n", configfile=write_config(tmp_path / "wrong.yaml", config), check=False)
    message = result.stdout + result.stderr
    assert result.returncode != 0, message[-3000:]
    assert named + ":" in message, message[-3000:]
    assert "Error validating config file" not in message  # the schema did accept it
    assert not (tmp_path / "results").exists()


def test_without_yade_a_dry_run_works_and_the_simulate_job_names_what_is_missing(tmp_path):
    """YADE is needed by the jobs that run it, not to read the workflow: with a launcher that is not
    on PATH the dry run plans every job, and the real run's first YADE job fails naming
    yade.executable (Snakemake prints the failed job's log)."""
    config = smoke_config()
    config["yade"]["executable"] = "yade-2099.01"
    config["scenes"] = {"case1": config["scenes"]["case1"]}
    config["scenes"]["case1"]["seeds"]["count"] = 1
    configfile = write_config(tmp_path / "no_yade.yaml", config)
    dry = snakemake(tmp_path, "-n", configfile=configfile, check=False)
    assert dry.returncode == 0, (dry.stdout + dry.stderr)[-3000:]
    assert job_counts(dry.stdout + dry.stderr)["simulate"] == 1
    run = snakemake(tmp_path, "--retries", "0", "results/smoke/case1/runs/1.npz", configfile=configfile, check=False)
    message = run.stdout + run.stderr
    assert run.returncode != 0, message[-3000:]
    assert "YADE is missing: yade.executable 'yade-2099.01' is not found on PATH" in message, message[-3000:]
    assert not (tmp_path / "results" / "smoke" / "case1" / "runs" / "1.npz").exists()


def test_points_near_the_limits_are_accepted(tmp_path):
    """The checks are not stricter than they say: a point just inside the wall, one below the height
    bound (0.262 m), a footing just narrower than the box, control volumes just narrower than case1's
    box (0.1196 m against 0.12 m) and just lower than the packing scene's bound (0.2074 m against
    0.2096 m) all dry-run."""
    config = smoke_config()
    _set(config, ("scenes", "case1", "measurement", "control_volume"), 0.1196**2)
    _set(config, ("scenes", "packing", "measurement", "control_volume"), 0.043)
    _set(config, ("scenes", "case1", "measurement", "points", "O"), [0.059, 0.26])
    _set(config, ("scenes", "case2", "simulation", "loading", "footing_width"), 0.19)
    result = snakemake(tmp_path, "-n", configfile=write_config(tmp_path / "edge.yaml", config), check=False)
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
