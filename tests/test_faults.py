"""Faults: a killed run resumes without losing, duplicating or recomputing finished runs; a corrupt
run file stops the pipeline naming it; a diverging run is recorded as failed with its cause; config
strings reach commands without a shell; nothing the pipeline starts listens on a host port."""

import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

from granular.io.ensemble_dataset import TIMING_VARIABLES
from granular.io.runfile import read_run
from workflow_util import (
    REPO,
    SNAKEMAKE,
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

SEED_FILE = re.compile(r"^\d+\.npz$")


def run_files(directory):
    return {p.name: p.stat().st_mtime_ns for p in directory.glob("*.npz") if SEED_FILE.match(p.name)}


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


def same_run(path, reference):
    """Bit-identical arrays (dtype included) and header, except the header's timing."""
    with np.load(path, allow_pickle=False) as got, np.load(reference, allow_pickle=False) as want:
        if got.files != want.files:
            return False
        for name in want.files:
            if name != "meta" and not (got[name].dtype == want[name].dtype and np.array_equal(got[name], want[name])):
                return False
        metas = [json.loads(str(f["meta"][()])) for f in (got, want)]
    for meta in metas:
        meta.pop("timing", None)
    return metas[0] == metas[1]


def process_identity(pid):
    """(start time, command line) of a live (not zombie) process, else None: a pid reused by another
    process has another start time."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        argv = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return None
    return None if fields[0] in ("Z", "X") else (fields[19], argv)


def survivors_of(tree, pgid, timeout=120):
    """The processes of `tree` ({pid: process_identity}) or of process group `pgid` still alive
    after waiting up to `timeout` s for them to end."""

    def alive():
        return {pid: i for pid, i in tree.items() if i and process_identity(pid) == i} | {
            pid: process_identity(pid) for pid in group_members(pgid)
        }

    wait_until(lambda: not alive(), timeout, interval=0.1)
    return alive()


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


PAUSE_HOOK = REPO / "tests" / "pause_write"  # sitecustomize.py: a pause inside numpy.savez


def pause_write_env(directory, claim, release=None):
    """The environment under which the first numpy.savez into `directory` pauses with its file open
    and writes "<path of that file>\n<pid>\n" to `claim` (tests/pause_write/sitecustomize.py)."""
    env = dict(os.environ, PAUSE_WRITE_IN=str(directory), PAUSE_WRITE_CLAIM=str(claim))
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(PAUSE_HOOK), os.environ.get("PYTHONPATH")]))
    if release:
        env["PAUSE_WRITE_RELEASE"] = str(release)
    return env


def open_by(pid, path):
    """Whether process `pid` has `path` open."""
    try:
        return any(os.readlink(fd) == str(path) for fd in Path(f"/proc/{pid}/fd").iterdir())
    except OSError:
        return False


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
        got.attrs.pop("created", None), want.attrs.pop("created", None)
        xr.testing.assert_identical(got, want)
        assert list(got["run"].values) == list(range(1, 7))


CRASH_ONCE = """#!/bin/sh
# a YADE that crashes (SIGKILL, as the OOM killer would) the first time it is started, then is YADE
marker="$(dirname "$0")/crashed-once"
if [ ! -e "$marker" ]; then : > "$marker"; kill -KILL $$; fi
exec yade "$@"
"""


def crash_once_config(tmp_path, retries):
    wrapper = tmp_path / "bin" / "yade-crash-once"
    wrapper.parent.mkdir(parents=True, exist_ok=True)
    wrapper.write_text(CRASH_ONCE)
    wrapper.chmod(0o755)
    config = smoke_config()
    config["scenes"] = {"case1": config["scenes"]["case1"]}
    config["scenes"]["case1"]["seeds"]["count"] = 1
    config["yade"].update(executable=str(wrapper), retries=retries)
    return write_config(tmp_path / f"crash{retries}.yaml", config), wrapper


def test_a_crashed_yade_is_retried_and_the_retry_is_the_run(tmp_path):
    """A transient crash (YADE killed by a signal) is not a recorded failure: the job fails, Snakemake's
    retry (yade.retries: 1) runs it again, and the run file equals a run that never crashed."""
    configfile, wrapper = crash_once_config(tmp_path, retries=1)
    target = "results/smoke/case1/runs/1.npz"
    result = snakemake(tmp_path / "work", target, configfile=configfile)
    assert (wrapper.parent / "crashed-once").exists()  # it did crash once
    assert "YADE exited with code -9 for seed 1" in result.stdout + result.stderr
    plain = smoke_config()
    plain["scenes"] = {"case1": plain["scenes"]["case1"]}
    plain["scenes"]["case1"]["seeds"]["count"] = 1
    snakemake(tmp_path / "plain", target, configfile=write_config(tmp_path / "plain.yaml", plain))
    assert read_run(tmp_path / "work" / target).meta["status"] == "ok"
    assert same_run(tmp_path / "work" / target, tmp_path / "plain" / target)


def test_a_crashed_yade_without_retries_fails_the_job_and_records_nothing(tmp_path):
    configfile, _ = crash_once_config(tmp_path, retries=0)
    target = "results/smoke/case1/runs/1.npz"
    result = snakemake(tmp_path / "work", target, configfile=configfile, check=False)
    assert result.returncode != 0
    assert "YADE exited with code -9 for seed 1" in result.stdout + result.stderr
    assert not (tmp_path / "work" / target).exists()  # not recorded as a failed run


def test_corrupt_run_file_stops_with_its_name(smoke_run, tmp_path):
    workdir, configfile = smoke_run
    subprocess.run(["cp", "-a", str(workdir), str(tmp_path / "copy")], check=True)
    copy = tmp_path / "copy"
    victim = copy / "results" / "smoke" / "case1" / "runs" / "2.npz"
    data = victim.read_bytes()
    victim.write_bytes(data[: len(data) // 3])  # truncated, and newer than its extract
    result = snakemake(copy, "results/smoke/case1/ensemble.nc", configfile=configfile, check=False)
    assert result.returncode != 0
    assert "results/smoke/case1/runs/2.npz" in result.stdout + result.stderr
    assert "not a readable run file" in result.stdout + result.stderr
    # and the extract's log has the traceback (every script sets up its log with granular.io.snakemake_job.start)
    log = (copy / "results" / "smoke" / "case1" / "logs" / "extract" / "2.log").read_text()
    assert "Traceback" in log and "RunFileError" in log and "not a readable run file" in log
    # nothing already computed is lost
    assert (copy / "results" / "smoke" / "case1" / "runs" / "1.npz").exists()
    assert (copy / "results" / "smoke" / "case1" / "extract" / "1.json").exists()


def test_diverging_run_is_recorded_as_failed_excluded_and_listed_in_the_report(tmp_path):
    config = smoke_config()
    unstable = json.loads(json.dumps(config["scenes"]["case1"]))
    unstable["seeds"]["count"] = 1
    unstable["simulation"]["testing"] = {"dt_factor": 50.0}
    config["scenes"] = {"case1": config["scenes"]["case1"], "unstable": unstable}
    config["scenes"]["case1"]["seeds"]["count"] = 2
    configfile = write_config(tmp_path / "unstable.yaml", config)
    snakemake(tmp_path, configfile=configfile)  # the whole study, analysis included
    ds = xr.open_dataset(tmp_path / "results" / "smoke" / "unstable" / "ensemble.nc")
    assert list(ds["status"].values) == ["failed"]
    assert "guard tripped" in str(ds["cause"].values[0])
    assert np.isnan(ds["extensive_stress"]).all()
    failed = (tmp_path / "results" / "smoke" / "unstable" / "failed_runs.tsv").read_text()
    assert "guard tripped" in failed and failed.splitlines()[1].startswith("1\t")
    # excluded from the statistics: the scene's analysis counts no successful run
    summary = json.loads((tmp_path / "results" / "smoke" / "summary.json").read_text())
    assert summary["scenes"]["unstable"]["n_ok"] == 0
    assert summary["scenes"]["case1"]["n_ok"] == 2
    # listed in the report's table of failed runs, with the cause
    listed = (tmp_path / "results" / "smoke" / "tables" / "failed_runs.csv").read_text().splitlines()
    assert len(listed) == 2 and listed[1].startswith("unstable,1,") and "guard tripped" in listed[1]
    # its VTK files (the first seed's, vtk.seeds' default) exist and are empty: nothing to show
    for part in ("grains", "contacts", "boundaries"):
        text = (tmp_path / "results" / "smoke" / "unstable" / "vtk" / f"1_final_{part}.vtu").read_text()
        assert 'NumberOfPoints="0"' in text, part
    snakemake(tmp_path, "--report", str(tmp_path / "report.html"), configfile=configfile)
    assert "failed_runs.csv" in (tmp_path / "report.html").read_text()
    # a failed run names its scene config like a finished one, so the gather can refuse mixed configs
    for scene, seed in (("unstable", 1), ("case1", 1)):
        scene_json = json.loads((tmp_path / "results" / "smoke" / scene / "scene.json").read_text())
        meta = read_run(tmp_path / "results" / "smoke" / scene / "runs" / f"{seed}.npz").meta
        canonical = json.dumps(scene_json, sort_keys=True, separators=(",", ":"))  # yade/FORMAT.md
        assert meta["config_hash"] == hashlib.sha256(canonical.encode()).hexdigest(), scene
    # recorded, so a rerun does not retry it
    again = snakemake(tmp_path, "-n", configfile=configfile)
    assert "Nothing to be done" in again.stdout + again.stderr


# Shell payloads in the one free-form config string that reaches a command line, yade.executable
# (scene and study names are restricted to [A-Za-z0-9_-] by the schema): directory names that are
# harmless as a path but create a marker file in the job's working directory if a shell ever parses
# the command. Two forms: command separators and command substitution.
MARKERS = ("PWNED_SEMICOLON", "PWNED_SUBSTITUTION")
PAYLOAD_DIRS = ("x;touch PWNED_SEMICOLON;y", "$(touch PWNED_SUBSTITUTION)")


def run_with_shell_payloads(tmp_path, snakefile):
    """One smoke case1 seed with yade.executable = <tmp>/x;touch …;y/$(touch …)/yade (a symlink to
    the real yade), through the given Snakefile. Returns (snakemake result, markers found anywhere
    under tmp_path or in the current directory)."""
    odd = tmp_path.joinpath(*PAYLOAD_DIRS)
    odd.mkdir(parents=True)
    (odd / "yade").symlink_to(shutil.which("yade"))
    config = smoke_config()
    config["yade"]["executable"] = str(odd / "yade")
    config["scenes"] = {"case1": config["scenes"]["case1"]}
    config["scenes"]["case1"]["seeds"]["count"] = 1
    configfile = write_config(tmp_path / "odd.yaml", config)
    result = subprocess.run(
        [
            SNAKEMAKE,
            "-s",
            str(snakefile),
            "--directory",
            str(tmp_path / "work"),
            "--cores",
            "1",
            "results/smoke/case1/runs/1.npz",
            "--configfile",
            str(configfile),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    found = sorted({p.name for m in MARKERS for p in [*tmp_path.rglob(m), Path.cwd() / m] if p.exists()})
    return result, found


def test_config_strings_reach_commands_without_a_shell(tmp_path):
    # no rule runs a shell command: every rule is a script, and YADE is started from an argument list
    for rules in (REPO / "workflow" / "rules").glob("*.smk"):
        assert not re.search(r"^\s+shell:", rules.read_text(), re.M), rules
    result, found = run_with_shell_payloads(tmp_path, REPO / "Snakefile")
    assert found == [], f"a shell ran a config value: {found}"
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-4000:]
    assert (tmp_path / "work" / "results" / "smoke" / "case1" / "runs" / "1.npz").exists()


def test_the_shell_payload_check_fails_when_a_command_goes_through_a_shell(tmp_path):
    """The check above has power: in a scratch copy of the workflow whose run_scene.py joins the YADE
    command into one string for `shell=True`, the same run leaves both markers behind."""
    copy = tmp_path / "repo"
    shutil.copytree(
        REPO,
        copy,
        symlinks=True,
        ignore=shutil.ignore_patterns(".git", ".venv", "results", ".snakemake", "__pycache__"),
    )
    script = copy / "workflow" / "scripts" / "run_scene.py"
    text = script.read_text()
    routed = text.replace(
        "proc = subprocess.Popen(command, ", "proc = subprocess.Popen(' '.join(command), shell=True, "
    )
    assert routed != text, "run_scene.py changed: update the shell-routing edit of this test"
    script.write_text(routed)
    _, found = run_with_shell_payloads(tmp_path / "run", copy / "Snakefile")
    assert found == sorted(MARKERS), found


def listening_inodes():
    """Socket inodes in TCP LISTEN state in this (the host's) network namespace."""
    inodes = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in open(table).read().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A":  # TCP_LISTEN
                inodes.add((fields[9], int(fields[1].rsplit(":", 1)[1], 16)))
    return inodes


def descendants(root):
    children = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = set(), [root]
    while todo:
        pid = todo.pop()
        found.add(pid)
        todo += children.get(pid, [])
    return found


def listening_ports_of(root):
    """Host-namespace ports on which `root` or its descendants listen."""
    listening = dict(listening_inodes())
    ports = set()
    for pid in descendants(root):
        for fd in Path(f"/proc/{pid}/fd").glob("*") if Path(f"/proc/{pid}/fd").exists() else []:
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:[") and target[8:-1] in listening:
                ports.add(listening[target[8:-1]])
    return ports


def yade_scene_under(root):
    """Whether `root` or one of its descendants runs yade/scene.py (not any YADE on the machine: other
    jobs' and other tests' YADE processes are not ours)."""
    for pid in descendants(root):
        try:
            argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if any(arg.endswith(b"yade/scene.py") for arg in argv):
            return True
    return False


def test_the_yade_watch_sees_only_its_own_process_tree():
    """A process whose command line names yade/scene.py outside the watched tree is not seen (a
    machine-wide pgrep would see it); one inside it is."""
    sleeper = [sys.executable, "-c", "import time; time.sleep(20)", "/x/yade/scene.py"]
    decoy = subprocess.Popen(sleeper)
    root = subprocess.Popen(["sh", "-c", "sleep 20"])
    inside = subprocess.Popen(
        ["sh", "-c", " ".join(sleeper[:1] + ["-c", "'import time; time.sleep(20)'"] + sleeper[3:]) + " & wait"],
        start_new_session=True,
    )
    try:
        # wait for both children to be there (on a loaded machine a start takes what it takes)
        assert wait_until(lambda: yade_scene_under(inside.pid) and yade_scene_under(decoy.pid), 120)
        assert subprocess.run(["pgrep", "-f", "yade/scene.py"], capture_output=True).returncode == 0
        assert not yade_scene_under(root.pid)
        assert yade_scene_under(inside.pid)
    finally:
        os.killpg(inside.pid, signal.SIGKILL)  # its own session: the shell and its python child
        for proc in (decoy, root, inside):
            proc.kill()
            proc.wait()


def ports_opened_by_a_run(tmp_path, isolate_network):
    """Host ports on which the run's processes listen: watched all through the run, and for certain
    while a YADE of the run is alive with its servers up: its first run-file write pauses (the hook of
    tests/pause_write) until the ports have been read, then goes on."""
    config = smoke_config()
    config["yade"]["isolate_network"] = isolate_network
    config["scenes"] = {"case1": config["scenes"]["case1"]}
    config["scenes"]["case1"]["seeds"]["count"] = 2
    configfile = write_config(tmp_path / "ports.yaml", config)
    runs = tmp_path / "results" / "smoke" / "case1" / "runs"
    runs.mkdir(parents=True)
    claim, release = tmp_path / "paused", tmp_path / "release"
    job = subprocess.Popen(
        [
            str(REPO / ".venv" / "bin" / "snakemake"),
            "-s",
            str(REPO / "Snakefile"),
            "results/smoke/case1/ensemble.nc",
            "--directory",
            str(tmp_path),
            "--cores",
            "2",
            "--configfile",
            str(configfile),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=pause_write_env(runs, claim, release),
    )
    seen = set()
    yade_seen = False
    try:
        while job.poll() is None:
            seen |= listening_ports_of(job.pid)
            yade_seen = yade_seen or yade_scene_under(job.pid)
            if claim.exists() and not release.exists():  # a YADE of the run, paused in its write
                writer = int(claim.read_text().split()[1])
                assert writer in descendants(job.pid) and yade_scene_under(job.pid)
                # YADE starts its servers before the scene runs: they are up, or isolated, by now
                seen |= listening_ports_of(job.pid)
                yade_seen = True
                release.touch()
            time.sleep(0.1)
    finally:
        release.touch()
    assert job.returncode == 0
    assert yade_seen and claim.exists(), "no YADE of the run was seen while it ran"
    return seen


def test_nothing_the_pipeline_starts_listens_on_a_host_port(tmp_path):
    seen = ports_opened_by_a_run(tmp_path, isolate_network=True)
    assert not seen, f"new listening ports on the host while the pipeline ran: {sorted(seen)}"


def test_the_port_watch_sees_yade_servers_when_not_isolated(tmp_path):
    # the check above can fail: bare YADE opens its telnet (9000+) and XMLRPC (21000+) servers
    seen = ports_opened_by_a_run(tmp_path, isolate_network=False)
    assert any(9000 <= port < 9100 or 21000 <= port < 21100 for port in seen), seen
