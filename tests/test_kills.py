"""Kills: a killed run resumes with the documented command without losing, duplicating or
recomputing finished runs, whether Snakemake dies between jobs, during an extract or in the middle
of a run file's write (no temporary is left, the rerun redoes that file). Runs that fail:
test_failed_runs.py; what the pipeline must not do to the machine: test_isolation.py."""

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
import xarray as xr

from fault_util import (
    descendants,
    open_by,
    pause_write_env,
    process_identity,
    run_files,
    same_run,
    survivors_of,
    yade_scene_under,
)
from granular.io.ensemble_dataset import TIMING_VARIABLES
from workflow_util import (
    REPO,
    dry_run_jobs,
    file_states,
    group_members,
    run_sh,
    simulate_jobs_in_log,
    smoke_config,
    snakemake,
    snakemake_command,
    wait_until,
    write_config,
)

pytestmark = pytest.mark.slow  # real YADE scenes (tests/README.md: not in the quick tier)


def test_killed_run_resumes_with_the_documented_command(tmp_path):
    config = smoke_config()
    config["scenes"] = {"case1": config["scenes"]["case1"]}
    config["scenes"]["case1"]["seeds"]["count"] = 6
    configfile = write_config(tmp_path / "kill.yaml", config)
    command = [
        str(REPO / "run.sh"),
        "--configfile",
        str(configfile),
        "--directory",
        str(tmp_path / "work"),
        "results/smoke/case1/ensemble.nc",
    ]
    runs = tmp_path / "work" / "results" / "smoke" / "case1" / "runs"
    first = subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wait_until(lambda: first.poll() is not None or len(run_files(runs) if runs.exists() else {}) >= 2, 600, 0.2)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait()
    wait_until(lambda: not group_members(first.pid), 120)
    finished = run_files(runs)
    assert 2 <= len(finished) < 6, "the kill must land in the middle of the ensemble"
    time.sleep(1.0)  # let mtimes of any rewrite differ

    second = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stdout[-2000:] + second.stderr[-4000:]
    after = run_files(runs)
    assert sorted(after) == [f"{seed}.npz" for seed in range(1, 7)]
    assert sorted(p.name for p in runs.iterdir()) == sorted(after)  # nothing else: no temporary
    # A file Snakemake had recorded as finished is kept as it was; only incomplete ones are redone.
    kept = [name for name in finished if after[name] == finished[name]]
    assert len(kept) >= len(finished) - 2, (finished, after)  # at most the two jobs caught running
    ds = xr.open_dataset(tmp_path / "work" / "results" / "smoke" / "case1" / "ensemble.nc")
    assert list(ds["run"].values) == list(range(1, 7))  # every seed exactly once
    assert set(ds["status"].values) == {"ok"}


def killed_case1_setup(tmp_path, count, n_particles=None):
    """smoke's case1 alone with `count` seeds, run once uninterrupted in tmp_path/reference: (config
    file, target, the work directory for the run to kill, its runs/)."""
    config = smoke_config()
    config["scenes"] = {"case1": config["scenes"]["case1"]}
    config["scenes"]["case1"]["seeds"]["count"] = count
    if n_particles:
        config["scenes"]["case1"]["simulation"]["n_particles"] = n_particles
    configfile = write_config(tmp_path / "kill.yaml", config)
    target = "results/smoke/case1/ensemble.nc"
    snakemake(tmp_path / "reference", target, configfile=configfile)  # uninterrupted
    work = tmp_path / "work"
    return configfile, target, work, work / "results" / "smoke" / "case1" / "runs"


def test_killed_snakemake_loses_duplicates_and_recomputes_nothing(tmp_path):
    """SIGKILL to the Snakemake of a run (only that process: it cannot pass the signal on) in the
    middle of simulate, then the same command again. Held to 0 lost, 0 duplicated, 0 recomputed:
    no YADE or job process of the killed run survives it (none writes a run file afterwards); every
    run file of a job the log had finished is untouched (bytes and mtime); the rerun does exactly the
    jobs that were running at the kill (read from the log after it) and those not started; every run file, redone or kept, is
    bit-identical to an uninterrupted run's; the ensemble holds every seed once. The rerun is
    ./run.sh (it lifts the lock the killed Snakemake left)."""
    configfile, target, work, runs = killed_case1_setup(tmp_path, 6, n_particles=300)
    # what ./run.sh runs (the workstation profile), minus its report
    command = snakemake_command(work, target, profiles=["workstation"], configfile=configfile)
    log_path = tmp_path / "killed.log"
    with open(log_path, "w") as log:
        first = subprocess.Popen(command, start_new_session=True, stdout=log, stderr=subprocess.STDOUT)

    def mid_ensemble():
        assert first.poll() is None, "the run ended before the kill"
        started, finished = simulate_jobs_in_log(log_path.read_text())
        return len(finished) >= 2 and len(finished) < len(started) and yade_scene_under(first.pid)

    assert wait_until(mid_ensemble, 600), "no moment with two runs finished and one running"
    tree = {pid: process_identity(pid) for pid in descendants(first.pid) - {first.pid}}
    first.kill()  # SIGKILL, to the Snakemake process alone
    first.wait()
    # the job processes notice within 0.2 s; wait for them (and every process of the run's group)
    survivors = survivors_of(tree, first.pid)
    assert not survivors, f"processes of the killed run survive it: {survivors}"
    # read after the kill: a job may have finished between the last look at the log and the kill
    started, finished = simulate_jobs_in_log(log_path.read_text())
    finished_seeds = {started[j] for j in finished}
    running = {started[j] for j in started if j not in finished}
    assert len(finished_seeds) >= 2 and running, (finished_seeds, running)
    kept = {f"{seed}.npz": file_states(runs)[f"{seed}.npz"] for seed in finished_seeds}
    # no temporary or other debris: only finished runs and runs of jobs caught running
    assert {p.name for p in runs.iterdir()} <= set(kept) | {f"{s}.npz" for s in running}
    # only what was running or not started is planned, and then done: every job caught running whose
    # run file is missing; one whose file and record Snakemake completed just before the kill (its
    # "Finished" line not printed yet) may be kept, and is checked bit for bit below
    planned = {
        int(j["wildcards"]["seed"])
        for j in dry_run_jobs(snakemake(work, target, "-n", configfile=configfile).stdout)
        if j["rule"] == "simulate"
    }
    not_started = set(range(1, 7)) - set(started.values())
    missing = {s for s in running if not (runs / f"{s}.npz").exists()}
    assert not_started | missing <= planned <= not_started | running, (planned, finished_seeds, running)
    time.sleep(1.0)  # a rewrite would show in the mtimes
    rerun = run_sh(work, configfile, target)  # the documented recovery: the same command again
    redone = {int(j["wildcards"]["seed"]) for j in dry_run_jobs(rerun.stdout + rerun.stderr) if j["rule"] == "simulate"}
    assert redone == planned
    after = file_states(runs)
    assert {name: after[name] for name in kept} == kept
    assert sorted(after) == [f"{seed}.npz" for seed in range(1, 7)]  # no temporary either
    reference = tmp_path / "reference" / "results" / "smoke" / "case1" / "runs"
    for name in after:
        assert same_run(runs / name, reference / name), name
    assert not same_run(runs / "1.npz", reference / "2.npz")  # the comparison can tell runs apart
    with xr.open_dataset(work / target) as ds:
        assert list(ds["run"].values) == list(range(1, 7)) and set(ds["status"].values) == {"ok"}


def test_a_kill_in_the_middle_of_a_run_file_write_leaves_no_temporary_and_the_rerun_redoes_it(tmp_path):
    """Deterministic, whatever the load: the first run-file write of the run pauses inside its
    numpy.savez with its temporary file written and open (a hook the test controls, in the YADE
    process's own Python), the whole run is SIGKILLed there (Ctrl-C's last resort, scancel), and the
    same command runs again. The rerun leaves nothing in runs/ but <seed>.npz, and redoes the killed
    seed bit-identically to an uninterrupted run."""
    configfile, target, work, runs = killed_case1_setup(tmp_path, 3)
    runs.mkdir(parents=True)
    claim = tmp_path / "paused"
    command = snakemake_command(work, target, profiles=["workstation"], configfile=configfile)
    with open(tmp_path / "killed.log", "w") as log:
        first = subprocess.Popen(
            command, start_new_session=True, stdout=log, stderr=subprocess.STDOUT, env=pause_write_env(runs, claim)
        )

    def paused():
        assert first.poll() is None, "the run ended without pausing in a write"
        return claim.exists()

    try:
        assert wait_until(paused, 600), "no run-file write paused"
        temporary, writer = claim.read_text().split()
        temporary, writer = Path(temporary), int(writer)
        # the writer is YADE (… scene.py <scene.json> <seed> <run file>), writing runs/<seed>.npz
        argv = Path(f"/proc/{writer}/cmdline").read_bytes().decode().split("\0")
        out = work / next(a for a in argv if a.endswith(".npz"))  # relative to the work directory
        seed = int(out.stem)
        assert out.parent == runs and any(a.endswith("yade/scene.py") for a in argv), argv
        assert temporary.parent == runs and temporary.exists() and open_by(writer, temporary)
        assert writer in group_members(first.pid)  # of this run
    finally:
        os.killpg(first.pid, signal.SIGKILL)  # the whole run, the paused writer with it
        first.wait()
    assert not survivors_of({}, first.pid)
    assert temporary.exists() and not (runs / f"{seed}.npz").exists()  # the kill landed mid-write

    run_sh(work, configfile, target)  # the documented recovery: the same command again
    left = sorted(p.name for p in runs.iterdir())
    assert left == [f"{s}.npz" for s in range(1, 4)], f"runs/ after the rerun: {left}"
    reference = tmp_path / "reference" / "results" / "smoke" / "case1" / "runs"
    for s in range(1, 4):
        assert same_run(runs / f"{s}.npz", reference / f"{s}.npz"), s
    with xr.open_dataset(work / target) as ds:
        assert list(ds["run"].values) == [1, 2, 3] and set(ds["status"].values) == {"ok"}


def test_killed_snakemake_during_extract_keeps_every_finished_file(tmp_path):
    """The same kill during extract (every run file already there): the run files are all untouched,
    so is every extract the log had finished; the rerun does only the extracts that were running or
    not started, no simulate; the ensemble equals an uninterrupted run's (timing values aside)."""
    configfile, target, work, _ = killed_case1_setup(tmp_path, 6)
    run_targets = [f"results/smoke/case1/runs/{seed}.npz" for seed in range(1, 7)]
    snakemake(work, *run_targets, configfile=configfile)  # simulate only
    scene_dir = work / "results" / "smoke" / "case1"
    runs_before = file_states(scene_dir / "runs")
    command = snakemake_command(work, target, profiles=["workstation"], configfile=configfile)
    log_path = tmp_path / "killed.log"
    with open(log_path, "w") as log:
        first = subprocess.Popen(command, start_new_session=True, stdout=log, stderr=subprocess.STDOUT)

    def mid_extracts():
        assert first.poll() is None, "the run ended before the kill"
        started, finished = simulate_jobs_in_log(log_path.read_text(), "extract")
        return finished and len(finished) < len(started)

    assert wait_until(mid_extracts, 600, interval=0.02), "no moment with an extract finished and one running"
    tree = {pid: process_identity(pid) for pid in descendants(first.pid) - {first.pid}}
    first.kill()
    first.wait()
    # an orphaned extract runs on to its end (it writes its own temporary, .<seed>.json.tmp-<pid>, not
    # the rerun's): wait until it has, so that it cannot replace a file under the rerun
    survivors = survivors_of(tree, first.pid)
    assert not survivors, f"processes of the killed run still running: {survivors}"
    started, finished = simulate_jobs_in_log(log_path.read_text(), "extract")
    finished_seeds = {started[j] for j in finished}
    running = {started[j] for j in started if j not in finished}
    extracts = file_states(scene_dir / "extract")
    kept = {f"{seed}.json": extracts[f"{seed}.json"] for seed in finished_seeds}
    planned = dry_run_jobs(snakemake(work, target, "-n", configfile=configfile).stdout)
    assert not [j for j in planned if j["rule"] == "simulate"]
    planned_seeds = {int(j["wildcards"]["seed"]) for j in planned if j["rule"] == "extract"}
    not_started = set(range(1, 7)) - set(started.values())
    assert not_started <= planned_seeds <= not_started | running, (planned_seeds, finished_seeds, running)
    time.sleep(1.0)
    rerun = run_sh(work, configfile, target)
    done = dry_run_jobs(rerun.stdout + rerun.stderr)
    assert {int(j["wildcards"]["seed"]) for j in done if j["rule"] == "extract"} == planned_seeds
    assert not [j for j in done if j["rule"] == "simulate"]
    assert file_states(scene_dir / "runs") == runs_before
    after = file_states(scene_dir / "extract")
    assert {name: after[name] for name in kept} == kept
    assert sorted(after) == [f"{seed}.json" for seed in range(1, 7)]  # no temporary left
    with xr.open_dataset(work / target) as got, xr.open_dataset(tmp_path / "reference" / target) as want:
        got, want = got.drop_vars(TIMING_VARIABLES), want.drop_vars(TIMING_VARIABLES)
        for attr in ("created", "history"):  # the attributes that differ run to run (workflow/DATASET.md)
            got.attrs.pop(attr, None), want.attrs.pop(attr, None)
        xr.testing.assert_identical(got, want)
        assert list(got["run"].values) == list(range(1, 7))
