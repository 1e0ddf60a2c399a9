"""The cluster path on a real scheduler: a one-node SLURM cluster on this machine (tests/slurm_cluster.py)
runs config/smoke.yaml through profiles/slurm (plus the profiles/slurm-test overlay), only the heavy jobs
go through sbatch (a packing's simulate and extract as one group job, the depositions as job arrays;
every seconds-long rule is a local rule, the Snakefile's `localrules:`), and the results equal a local
run's bit for bit, except the timing-dependent values. Needs root and Debian's slurm-wlm + munge
(tools/install.sh test)."""

import atexit
import json
import re
import signal
import subprocess
import time
from collections import Counter

import numpy as np
import pytest
import xarray as xr

from granular.io.ensemble_dataset import TIMING_VARIABLES
from slurm_cluster import MIN_JOB_AGE_S, Cluster, unavailable_reason
from workflow_util import file_states, job_counts, smoke_config, snakemake_command, study_config, write_config

SCENES = ("case1", "case2", "packing")
# The rules whose jobs go to the cluster (the Snakefile's comment above `localrules:` says why); every
# other rule is a local rule. vtk joins its packing's job (the profile's group `packing`).
HEAVY_RULES = {
    "simulate",
    "simulate_snapshots",
    "extract",
    "deposit",
    "gather_grains",
    "correlate_scene",
    "band_samples",
}
# Beyond the ensembles, the SLURM run asks for a few outputs of seconds-long rules, which must run
# on the login node: the analysis and figure of a scene, the failed runs and the planning table.
LOCAL_TARGETS = ("case1/figures/pdfs.png", "tables/failed_runs.csv", "tables/planning.csv")
TIMING_ATTRS = ("created", "history")  # the dataset attributes that differ run to run (workflow/DATASET.md)
TIMING_META = ("timing",)  # run-file header keys that do
SLURM_PROFILES = ("slurm", "slurm-test")  # the cluster's profile, then the test cluster's settings
# s, a bound, not a timing: the run takes 2–4 min here on a quiet machine; several times that on a
# loaded one still passes, and it stays below the time slurmctld keeps finished jobs (MIN_JOB_AGE_S),
# after which the squeue status check would never see a job finish
SNAKEMAKE_TIMEOUT = 1800
assert SNAKEMAKE_TIMEOUT < MIN_JOB_AGE_S / 1.5


@pytest.fixture(scope="module")
def cluster():
    reason = unavailable_reason()
    if reason:  # ./test.sh installs slurm-wlm and munge: a missing one is a broken install, not a skip
        pytest.fail(f"cannot bring up SLURM: {reason}")
    one_node = Cluster()
    atexit.register(one_node.stop)  # also if the test process is interrupted past the finalizer

    def interrupted(signum, frame):  # SIGTERM (a CI timeout): unwind, so the finalizer runs
        raise KeyboardInterrupt(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, interrupted)
    try:
        one_node.start()  # stops what it started if it cannot finish starting
        yield one_node
    finally:
        one_node.stop()
        signal.signal(signal.SIGTERM, previous)


@pytest.fixture(scope="module")
def slurm_run(cluster, tmp_path_factory, request):
    """config/smoke.yaml through the SLURM profile, in a scratch directory: (workdir, log, seconds).
    The local reference run (smoke_run) is made first, unless an earlier test made it already: run
    side by side they would share the two cores and the SLURM run's time bound."""
    request.getfixturevalue("smoke_run")
    workdir = tmp_path_factory.mktemp("slurm")
    configfile = write_config(workdir / "smoke.yaml", smoke_config())
    targets = [f"results/smoke/{scene}/ensemble.nc" for scene in SCENES]
    targets += [f"results/smoke/{target}" for target in LOCAL_TARGETS]
    command = snakemake_command(workdir, *targets, profiles=SLURM_PROFILES, configfile=configfile)
    start = time.monotonic()
    output = workdir / "snakemake.log"
    with open(output, "w") as out:
        run = subprocess.Popen(
            command,
            cwd=workdir,
            env=cluster.env(),
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT,
            text=True,
        )
    try:
        returncode = run.wait(timeout=max(1.0, start + SNAKEMAKE_TIMEOUT - time.monotonic()))
    except subprocess.TimeoutExpired:
        pytest.fail(
            f"the SLURM run did not finish in {SNAKEMAKE_TIMEOUT} s\n"
            f"{output.read_text()[-6000:]}\n{squeue_table(cluster)}\n{cluster.logs()}"
        )
    finally:
        if run.poll() is None:
            run.kill()  # the cluster's finalizer cancels what it left queued or running
            run.wait(timeout=30)
    seconds = time.monotonic() - start
    log = output.read_text()
    if returncode != 0:
        pytest.fail(
            f"snakemake through SLURM failed ({returncode}):\n{log[-10000:]}\n"
            f"{squeue_table(cluster)}\n{slurm_job_logs(workdir)}\n{cluster.logs()}"
        )
    return workdir, log, seconds


def squeue_table(cluster):
    try:
        return "squeue:\n" + "\n".join(str(job) for job in cluster.jobs())
    except Exception as e:  # only for a failure message
        return f"squeue failed: {e}"


def slurm_job_logs(workdir, tail=2000):
    logs = sorted((workdir / ".snakemake" / "slurm_logs").rglob("*.log"))
    return "\n".join(f"--- {p.relative_to(workdir)}\n{p.read_text(errors='replace')[-tail:]}" for p in logs)


def rule_of(comment):
    """The plugin's job comment is rule_<rule>[_wildcards_<first job's wildcards>]."""
    return comment.removeprefix("rule_").split("_wildcards_")[0]


def test_every_job_went_through_slurm(cluster, slurm_run):
    workdir, log, seconds = slurm_run
    run_id = re.search(r"SLURM run ID: (\S+)", log)
    assert run_id, log[-3000:]
    jobs = [job for job in cluster.jobs() if job["name"] == run_id.group(1)]
    # slurmctld still knows every job of the run (MinJobAge, MIN_JOB_AGE_S): one row per job or array task
    assert jobs and all(job["state"] == "COMPLETED" for job in jobs), squeue_table(cluster)
    per_rule = Counter(rule_of(job["comment"]) for job in jobs)
    seeds = sum(smoke_config()["scenes"][scene]["seeds"]["count"] for scene in SCENES)
    deposits = smoke_config()["scenes"]["case2"]["seeds"]["count"]  # Case 2's depositions, one per seed
    # a packing's simulate and extract are one cluster job (the profile's group "packing"): one job
    # per seed, not two; no simulate or extract goes in on its own
    # (the plugin names a group job after its group and rules: packing_extract_simulate)
    per_rule = Counter("packing" if rule.startswith("packing_") else rule for rule in per_rule.elements())
    # only the heavy jobs: the scene and deposition configs, the gathers, the analysis, the figure, the
    # failed runs and the planning table ran on the login node (local rules), not through sbatch
    # (before the Snakefile's localrules, this run's 15 jobs included 3 scene_config, 1
    # deposition_config and 3 gather, each a seconds-long cluster job)
    assert per_rule == {"deposit": deposits, "packing": seeds}, per_rule
    for target in LOCAL_TARGETS:
        assert (workdir / "results" / "smoke" / target).exists(), target
    # and in those jobs both ran: every seed has its run file and its extract
    for scene in SCENES:
        for seed in range(1, smoke_config()["scenes"][scene]["seeds"]["count"] + 1):
            for path in (f"runs/{seed}.npz", f"extract/{seed}.json"):
                assert (workdir / "results" / "smoke" / scene / path).exists(), (scene, path)
    # the depositions of one deposition config become ready together: they go in as (at least) one array
    array_tasks = Counter(rule_of(job["comment"]) for job in jobs if "_" in job["id"])
    assert array_tasks["deposit"] >= 2, squeue_table(cluster)
    assert re.search(r"Submitted array job .* SLURM job ID \d+", log), log[-3000:]
    # Snakemake saw the same ids: every job id squeue lists was named in Snakemake's output
    named = set(re.findall(r"SLURM jobid (\d+)", log)) | set(re.findall(r"SLURM job ID (\d+)", log))
    assert {job["id"].split("_")[0] for job in jobs} == named
    print(f"SLURM run: {seconds:.0f} s, {len(jobs)} jobs/tasks, array tasks {dict(array_tasks)}")


@pytest.mark.parametrize("scene", SCENES)
def test_run_files_equal_a_local_run(slurm_run, smoke_run, scene):
    workdir, _, _ = slurm_run
    local, _ = smoke_run
    runs = sorted(p.name for p in (local / "results" / "smoke" / scene / "runs").glob("*.npz"))
    assert runs == sorted(p.name for p in (workdir / "results" / "smoke" / scene / "runs").glob("*.npz"))
    assert len(runs) == smoke_config()["scenes"][scene]["seeds"]["count"]
    for name in runs:
        with (
            np.load(workdir / "results" / "smoke" / scene / "runs" / name, allow_pickle=False) as on_slurm,
            np.load(local / "results" / "smoke" / scene / "runs" / name, allow_pickle=False) as here,
        ):
            assert on_slurm.files == here.files
            for array in here.files:
                if array == "meta":
                    continue
                # YADE -j1 is deterministic: bit-identical, dtype included
                assert on_slurm[array].dtype == here[array].dtype, (name, array)
                assert np.array_equal(on_slurm[array], here[array]), (name, array)
            meta_slurm, meta_here = (json.loads(str(f["meta"][()])) for f in (on_slurm, here))
            for key in TIMING_META:
                meta_slurm.pop(key, None), meta_here.pop(key, None)
            assert meta_slurm == meta_here, name


@pytest.mark.parametrize("scene", SCENES)
def test_datasets_equal_a_local_run(slurm_run, smoke_run, scene):
    workdir, _, _ = slurm_run
    local, _ = smoke_run
    with (
        xr.open_dataset(workdir / "results" / "smoke" / scene / "ensemble.nc") as on_slurm,
        xr.open_dataset(local / "results" / "smoke" / scene / "ensemble.nc") as here,
    ):
        on_slurm, here = (ds.drop_vars(TIMING_VARIABLES).load() for ds in (on_slurm, here))
    for ds in (on_slurm, here):
        for attr in TIMING_ATTRS:
            del ds.attrs[attr]
    # every data variable, coordinate and attribute, exactly (NaN equal to NaN)
    xr.testing.assert_identical(on_slurm, here)


def slurm_dry_run(cluster, workdir, configfile):
    """snakemake -n through profiles/slurm (+ slurm-test), as the cluster's login node would run it."""
    command = snakemake_command(workdir, "-n", profiles=SLURM_PROFILES, configfile=configfile)
    result = subprocess.run(
        command, cwd=workdir, env=cluster.env(), stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return result.stdout + result.stderr


def test_slurm_dry_run_of_a_study_after_another_plans_nothing_and_keeps_to_its_folder(cluster, studies):
    """One results folder per study, through the cluster profile: after study A and study B (the same
    scene name, another scene config) ran, neither has anything left to do, and a third study plans
    only its own files."""
    workdir, study_a, study_b, a_files, _ = studies
    for configfile in (study_a, study_b):
        planned = slurm_dry_run(cluster, workdir, configfile)
        assert job_counts(planned) == {} and "Nothing to be done" in planned, planned[-3000:]
    assert file_states(workdir / "results" / "study_a") == a_files
    study_c = write_config(workdir / "c.yaml", study_config("study_c", n_particles=120))
    planned = slurm_dry_run(cluster, workdir, study_c)
    counts = job_counts(planned)
    assert counts.get("simulate") == 2 and counts.get("gather") == 1, counts
    files = re.findall(r"^\s+(?:output|log|benchmark): (.+)$", planned, re.M)
    files = [f.strip() for line in files for f in line.split(",")]
    assert files and all(f.startswith("results/study_c/") for f in files), files
    assert file_states(workdir / "results" / "study_a") == a_files
    assert not (workdir / "results" / "study_c").exists()  # a dry run writes nothing


def test_each_packing_of_an_adaptive_scene_is_one_job(cluster, tmp_path):
    """Batches through the cluster profile: a target too strict to be met runs smoke's case1 to
    max_count in batches of 2. The decision after a batch makes the next batch's packings ready
    together; each packing (simulate and extract, the group `packing`) goes to SLURM as one job,
    two per batch; the decisions run on the login node (a local rule), not as SLURM jobs."""
    study = "adaptive_slurm"
    config = study_config(study, n_particles=120, seeds=2)
    config["scenes"]["case1"]["target"] = {"relative_se": 0.001, "max_count": 4, "batch": 2}
    configfile = write_config(tmp_path / "adaptive.yaml", config)
    target = f"results/{study}/case1/ensemble.nc"
    command = snakemake_command(tmp_path, target, profiles=SLURM_PROFILES, configfile=configfile)
    result = subprocess.run(
        command,
        cwd=tmp_path,
        env=cluster.env(),
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=SNAKEMAKE_TIMEOUT,
    )
    log = result.stdout + result.stderr
    assert result.returncode == 0, f"{log[-6000:]}\n{squeue_table(cluster)}\n{slurm_job_logs(tmp_path)}"
    run_id = re.search(r"SLURM run ID: (\S+)", log).group(1)
    jobs = [job for job in cluster.jobs() if job["name"] == run_id]
    assert jobs and all(job["state"] == "COMPLETED" for job in jobs), squeue_table(cluster)
    rules = Counter(rule_of(job["comment"]) for job in jobs)
    packings = [job for job in jobs if rule_of(job["comment"]).startswith("packing_")]
    assert len(packings) == 4 and not {"simulate", "extract"} & set(rules), rules  # 2 batches x 2 seeds
    assert "decide_batch" not in {rule_of(job["comment"]) for job in jobs}
    decisions = [json.loads((tmp_path / f"results/{study}/case1/target/batch_{k}.json").read_text()) for k in (0, 1)]
    assert [(d["n_runs"], d["stop"]) for d in decisions] == [(2, False), (4, True)]
    with xr.open_dataset(tmp_path / target) as ds:
        assert list(ds["run"].values) == [1, 2, 3, 4]


@pytest.mark.quick
def test_every_rule_is_a_local_rule_or_a_heavy_one(repo):
    """The Snakefile's `localrules:` names every rule that is not heavy (HEAVY_RULES) and no heavy
    one; a rule with `localrule: True` of its own counts as local. A new rule must be put on one side."""
    snakefile = (repo / "Snakefile").read_text()
    block = re.search(r"^localrules:\n((?:    \w+,?\n)+)", snakefile, re.M)
    assert block, "no localrules: block in the Snakefile"
    local = set(re.findall(r"\w+", block.group(1)))
    rules = {}
    for path in [repo / "Snakefile", *sorted((repo / "workflow" / "rules").glob("*.smk"))]:
        text = path.read_text()
        for m in re.finditer(r"^(?:rule|checkpoint) (\w+):\n((?:(?:    .*)?\n)*)", text, re.M):
            rules[m.group(1)] = "    localrule: True" in m.group(2)
        for m in re.finditer(r"^\s*use rule \w+ as (\w+) with:", text, re.M):  # a rule made from another
            rules.setdefault(m.group(1), False)
    local |= {name for name, own in rules.items() if own}
    assert HEAVY_RULES <= set(rules), HEAVY_RULES - set(rules)
    assert not HEAVY_RULES & local, HEAVY_RULES & local
    assert set(rules) - HEAVY_RULES == local & set(rules), {
        "neither local nor heavy": set(rules) - HEAVY_RULES - local,
        "local but no such rule": local - set(rules),
    }
