"""Which jobs a config change reruns, by real Snakemake on a copy of the smoke study: a
print or launch setting (yade:) reruns nothing, and a run made after such a change pools with the
old ones (config_hash covers the scene's physics only); an analysis key reruns only the jobs that
read it; a scene's physics or measurement key reruns exactly that scene's jobs and the study jobs
that read them. Snakemake's own plan (a dry run) names the jobs; a real run confirms "nothing"."""

import hashlib
import json
import shutil
import subprocess
from collections import Counter

import pytest
import xarray as xr

from granular.io.runfile import read_run
from workflow_util import dry_run_jobs, file_states, smoke_config, snakemake, write_config

SMOKE = smoke_config()
SCENES = list(SMOKE["scenes"])
# the planning table reads every scene's ensemble.nc and simulate benchmarks
STUDY_JOBS = ("summary", "plot_study", "failed_runs", "planning")
# the independence tables and figures read every scene's analysis.json and correlation.json
INDEPENDENCE_JOBS = Counter({("independence", None): 1, ("plot_independence", None): 1})
# a Case 2 scene's response to the footing reads its ensemble.nc and analysis.json
RESPONSE_JOBS = {s: Counter({("response_scene", s): 1} if SMOKE["scenes"][s]["case"] == 2 else {}) for s in SCENES}


@pytest.fixture(scope="module")
def study(smoke_run, tmp_path_factory):
    """A copy of the smoke study, up to date with config/smoke.yaml (other tests add seeds to theirs)."""
    workdir = tmp_path_factory.mktemp("reruns") / "work"
    subprocess.run(["cp", "-a", str(smoke_run[0]), str(workdir)], check=True)
    snakemake(workdir, configfile=write_config(workdir / "smoke.yaml", SMOKE))
    return workdir


def changed(*edits):
    """The smoke config with each (key path, value) of `edits` set."""
    config = json.loads(json.dumps(SMOKE))
    for keys, value in edits:
        node = config
        for key in keys[:-1]:
            node = node.setdefault(key, {})
        node[keys[-1]] = value
    return config


def planned(workdir, config, name="changed.yaml"):
    """Counter of (rule, scene) over the jobs Snakemake would run for `config` (scene None for a
    study job), without the aggregating `all`."""
    result = snakemake(workdir, "-n", configfile=write_config(workdir / name, config))
    jobs = dry_run_jobs(result.stdout)
    return Counter((j["rule"], j["wildcards"].get("scene")) for j in jobs if j["rule"] != "all")


def seeds(scene):
    return SMOKE["scenes"][scene]["seeds"]["count"]


def scene_jobs(scene, *, simulate):
    """Every per-scene job of `scene` from the simulation on (simulate=True) or from the extraction on."""
    jobs = Counter(
        {("extract", scene): seeds(scene), ("gather", scene): 1, ("analyse_scene", scene): 1, ("plot_scene", scene): 1}
    )
    # grains.nc and its correlation (gather.grains, on by default): its attributes carry the measurement
    jobs += Counter({("gather_grains", scene): 1, ("correlate_scene", scene): 1}) + INDEPENDENCE_JOBS
    # the pooled band samples of grains.nc and the study's band planning table
    jobs += Counter({(rule, scene): 1 for rule in BAND_RULES}) + BAND_PLANNING
    jobs += RESPONSE_JOBS[scene]
    if simulate:
        jobs.update({("scene_config", scene): 1, ("simulate", scene): seeds(scene), ("plot_packing", scene): 1})
        jobs.update({("vtk", scene): 1, ("vtk_series", scene): 1})  # the first seed's final state and its .pvd
        if "loading" in SMOKE["scenes"][scene]["simulation"]:  # Case 2: its deposition, one per seed
            jobs.update({("deposition_config", None): 1, ("deposit", None): seeds(scene), ("vtk", scene): 1})
    return jobs


BAND_RULES = ("band_samples", "band_tests", "plot_bands")
BAND_PLANNING = Counter({("band_planning", None): 1})
PRINT_AND_LAUNCH = [
    (("yade", "progress_interval_s"), 7.0),
    (("yade", "isolate_network"), False),
    (("yade", "retries"), 3),
    (("yade", "runtime_minutes"), 5),
    (("yade", "mem_mb"), 800),
]


def test_print_and_launch_settings_rerun_nothing(study):
    before = file_states(study / "results")
    edits = PRINT_AND_LAUNCH + [(("yade", "executable"), shutil.which("yade"))]
    for edit in edits:
        assert planned(study, changed(edit)) == Counter(), edit
    snakemake(study, configfile=write_config(study / "changed.yaml", changed(*edits)))  # for real
    assert file_states(study / "results") == before


def test_scene_json_and_config_hash_hold_the_physics_only(study):
    scene = study / "results" / "smoke" / "case1" / "scene.json"
    physics = json.loads(scene.read_text())
    assert physics.pop("name") == "case1"
    assert "progress_interval_s" not in physics
    assert physics["n_particles"] == SMOKE["scenes"]["case1"]["simulation"]["n_particles"]
    canonical = json.dumps(json.loads(scene.read_text()), sort_keys=True, separators=(",", ":"))
    want = hashlib.sha256(canonical.encode()).hexdigest()
    for seed in range(1, seeds("case1") + 1):
        assert read_run(scene.parent / "runs" / f"{seed}.npz").meta["config_hash"] == want


def test_a_print_setting_in_a_scene_is_refused_naming_where_it_goes(study, tmp_path):
    config = changed((("scenes", "case1", "simulation", "progress_interval_s"), 5.0))
    result = snakemake(tmp_path, "-n", configfile=write_config(tmp_path / "bad.yaml", config), check=False)
    message = result.stdout + result.stderr
    assert result.returncode != 0
    assert "scenes.case1.simulation.progress_interval_s" in message and "yade.progress_interval_s" in message


ANALYSIS_KEYS = {
    "pdf_bins": ((("analysis", "pdf_bins"), 30), Counter({("plot_scene", s): 1 for s in SCENES})),
    "application.trials": (
        (("analysis", "application", "trials"), 500),
        Counter({("application", None): 1, ("summary", None): 1, ("plot_study", None): 1})
        + Counter({("correlate_scene", s): 1 for s in SCENES})  # the measured frame's Monte Carlo
        + INDEPENDENCE_JOBS,
    ),
    "bands.bootstrap": (
        (("analysis", "bands", "bootstrap"), 99),
        Counter({(rule, s): 1 for rule in ("band_tests", "plot_bands") for s in SCENES}) + BAND_PLANNING,
    ),
    "ks_mc": (
        (("analysis", "ks_mc"), 19),
        Counter(
            {
                **{(rule, s): 1 for rule in ("analyse_scene", "plot_scene") for s in SCENES},
                ("application", None): 1,
                ("summary", None): 1,
                ("plot_study", None): 1,
            }
        )
        + INDEPENDENCE_JOBS
        + sum(RESPONSE_JOBS.values(), Counter()),
    ),
}


@pytest.mark.parametrize("key", ANALYSIS_KEYS)
def test_an_analysis_key_reruns_only_the_jobs_that_read_it(study, key):
    edit, want = ANALYSIS_KEYS[key]
    assert planned(study, changed(edit)) == want


def test_a_physics_key_reruns_exactly_that_scenes_packings_and_what_reads_them(study):
    got = planned(study, changed((("scenes", "case2", "simulation", "young_modulus"), 2.0e10)))
    # case2 is not the application's scene (case1): the application is not redone
    assert got == scene_jobs("case2", simulate=True) + Counter({(rule, None): 1 for rule in STUDY_JOBS})


def test_a_measurement_key_reextracts_that_scene_without_resimulating(study):
    got = planned(study, changed((("scenes", "case1", "measurement", "profile", "bin_height"), 0.012)))
    assert got == scene_jobs("case1", simulate=False) + Counter(
        {(rule, None): 1 for rule in STUDY_JOBS + ("application",)}
    )


def test_a_run_made_after_a_print_setting_change_pools_with_the_old_runs(study, tmp_path):
    """The new packing's run file has the old runs' config_hash, so the gather pools it with them."""
    workdir = tmp_path / "work"
    subprocess.run(["cp", "-a", str(study), str(workdir)], check=True)
    config = changed((("yade", "progress_interval_s"), 0.5))
    config["scenes"]["case1"]["seeds"]["count"] += 1
    new_seed = seeds("case1") + 1
    assert planned(workdir, config)[("simulate", "case1")] == 1
    snakemake(workdir, "results/smoke/case1/ensemble.nc", configfile=workdir / "changed.yaml")
    runs = workdir / "results" / "smoke" / "case1" / "runs"
    hashes = {read_run(runs / f"{seed}.npz").meta["config_hash"] for seed in range(1, new_seed + 1)}
    assert len(hashes) == 1, hashes
    with xr.open_dataset(runs.parent / "ensemble.nc") as ds:
        assert list(ds["run"].values) == list(range(1, new_seed + 1))
        assert set(ds["status"].values) == {"ok"}


def test_a_target_is_no_physics_it_plans_the_decision_and_no_packing(study):
    """A `target:` block is not part of the scene (scene.json, config_hash): added to case1,
    whose first batch (its seeds block) is made, the plan starts at the first batch decision and
    holds no simulate, extract or scene_config job (the jobs after the decision are listed because a
    dry run cannot know the decision; tests/test_adaptive.py runs it)."""
    got = planned(study, changed((("scenes", "case1", "target"), {"relative_se": 0.9, "max_count": seeds("case1")})))
    assert got[("decide_batch", "case1")] == 1, got
    assert not {rule for rule, _ in got} & {"simulate", "extract", "scene_config"}, got
