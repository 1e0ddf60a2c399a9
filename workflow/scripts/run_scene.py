"""Run one YADE scene for one seed (rule `simulate`), or a shared deposition (rule `deposit`).

The scene's exit code decides what happens (yade/FORMAT.md):
0 → the scene wrote the run file (the deposit); 3 (guard) or 4 (not converged) → the run is
recorded as failed in a run file with status "failed" and the cause, so the ensemble goes on and the
run is not retried (a deposit: a status file with the cause and an empty state file, and every scene
that shares it records its run as failed with that cause, without starting YADE); anything else (bad
config, crash, kill) → this job fails, and Snakemake's `retries` try it again.
"""

import os

SNAKEMAKE_PID = os.getppid()  # first thing: the Snakemake that started this job (see run_yade)

import json  # noqa: E402
import shutil  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

from granular.checkout import yade_module  # noqa: E402
from granular.io.outputs import atomic_path  # noqa: E402
from granular.io.runfile import FORMAT_VERSION, write_failed_run  # noqa: E402
from granular.io.snakemake_job import fail, start  # noqa: E402
from granular.io.snapshots import write_empty_snapshots  # noqa: E402

RECORDED_FAILURES = {3: "guard", 4: "not converged"}
UNREADABLE = yade_module("deposit_checks").UNREADABLE  # the scene's refusal of a corrupt deposit


# How often YADE prints is not part of the scene (config_hash covers the scene config only): it is
# passed outside it, in the environment.
PROGRESS_ENV = "SCENE_PROGRESS_INTERVAL_S"
# Snapshots (yade/snapshots.py) are no part of the scene either: they read the state only.
SNAPSHOTS_ENV = "SCENE_SNAPSHOTS"


def snapshot_request(sm, path, from_deposit):
    """SCENE_SNAPSHOTS for this job: the scene's snapshot stages (config scenes.<scene>.snapshots) that
    this job runs (from a deposit, the footing only) and the snapshot file."""
    block = sm.config["scenes"][sm.wildcards.scene]["snapshots"]
    stages = ("footing",) if from_deposit else ("deposition", "footing")
    return {"path": path, **{stage: block[stage] for stage in stages if stage in block}}


def missing_launcher(yade):
    """Why the job cannot start YADE, or None. Checked by the job that runs it, not when the workflow
    is read: a dry run, a report build or the analysis of finished runs need no YADE."""
    if shutil.which(yade["executable"]) is None:
        return (
            f"YADE is missing: yade.executable {yade['executable']!r} is not found on PATH (nor as an "
            "executable file); install YADE (tools/install.sh) or give its full path"
        )
    if yade["isolate_network"] and shutil.which("unshare") is None:
        return (
            "yade.isolate_network: true needs `unshare` (util-linux) on PATH; install it or set isolate_network: false"
        )
    return None


def yade_command(yade, scene_script, scene_json, seed, out, mode=()):
    """`yade`: the config's `yade:` block (launcher, network isolation); `mode`: the scene's
    --deposit or --from-deposit <file> (yade/scene.py)."""
    command = [yade["executable"], "-n", "-x", "-j1", scene_script, *mode, scene_json, str(seed), out]
    if yade["isolate_network"]:
        command = ["unshare", "--net", "--map-root-user"] + command
    return command


def last_message(log_path, offset=0):
    """The last non-empty line of the log from byte `offset` on (YADE's part of it)."""
    with open(log_path, "rb") as f:
        f.seek(offset)
        text = f.read().decode(errors="replace")
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return lines[-1] if lines else "no message"


def orphaned():
    """Whether the Snakemake that started this job is gone: this process was re-parented since it
    started, or it was already (to PID 1) when it started, before SNAKEMAKE_PID was read. (Not "the
    parent is no snakemake": under SLURM a job step's parent may be srun or slurmstepd.)"""
    return SNAKEMAKE_PID == 1 or os.getppid() != SNAKEMAKE_PID


def run_yade(command, log_file, env, poll_s=0.2):
    """Run YADE to its end and return its exit code, but never leave it behind: if the Snakemake that
    started this job dies (even by SIGKILL, which it cannot pass on), this process is re-parented and
    kills YADE; a SIGTERM to this job does the same. An orphaned YADE would go on computing and write
    a run file after the killed run, under the rerun's feet."""
    previous = signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))
    if orphaned():  # Snakemake died before this job got here: do not start YADE
        fail("the Snakemake that started this job is gone: YADE not started")
    proc = subprocess.Popen(command, stdout=log_file, stderr=subprocess.STDOUT, env=env)
    try:
        while True:
            try:
                return proc.wait(timeout=poll_s)
            except subprocess.TimeoutExpired:
                if orphaned():
                    fail(f"the Snakemake that started this job is gone: YADE (pid {proc.pid}) stopped")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        signal.signal(signal.SIGTERM, previous)


# Temporaries of the writer before the kill-safe writers of atomic_path
# (tempfile.mkstemp(prefix=".tmp-", suffix=".npz")): not named after their target, they match
# runs/*.npz. No writer makes them any more, so any one of them is debris of a killed write.
LEGACY_TEMPORARIES = ".tmp-*.npz"


def write_status(path, status):
    with atomic_path(path) as tmp, open(tmp, "w") as f:
        json.dump(status, f, sort_keys=True)


def failed_meta(config_path, seed, code, cause):
    """A failed run's meta: the scene's own config_hash (yade/runfile.py), so the gather can tell a
    failed run's config too."""
    scene = json.loads(Path(config_path).read_text())
    return {
        "format_version": FORMAT_VERSION,
        "status": "failed",
        "seed": seed,
        "scene": scene.get("name"),
        "config_hash": yade_module("runfile").config_hash(scene),
        "exit_code": code,
        "kind": RECORDED_FAILURES[code],
        "cause": cause,
    }


def record_failed_run(out, meta):
    with atomic_path(out) as tmp, open(tmp, "wb") as f:
        write_failed_run(f, meta)


def no_frames(path, meta):
    """A failed run's snapshot file when YADE wrote none (it writes the frames up to a guard's stop):
    no frames, the failure's meta."""
    if path and not Path(path).exists():
        write_empty_snapshots(path, meta)


def main(sm):
    logger = start(sm)  # also removes the stale temporaries of this job's outputs (granular.io.snakemake_job.start)
    deposit_job = sm.rule == "deposit"
    out, log = (sm.output.state if deposit_job else sm.output.run), sm.log[0]
    snapshots_out = sm.output.get("snapshots")  # rule simulate_snapshots
    if snapshots_out:
        Path(snapshots_out).unlink(missing_ok=True)  # the frames of an earlier run are not this run's
    seed = int(sm.wildcards.seed)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    for stale in Path(out).parent.glob(LEGACY_TEMPORARIES):
        stale.unlink(missing_ok=True)
        logger.info("removed %s, left by a killed writer", stale)
    mode = ["--deposit"] if deposit_job else []
    if "deposit" in sm.input.keys():  # Case 2: the footing stages on the shared deposited packing
        status = json.loads(Path(sm.input.deposit_status).read_text())
        if status["status"] != "ok":
            cause = f"deposition failed: {status['cause']}"
            record_failed_run(out, failed_meta(sm.input.config, seed, status["exit_code"], cause))
            logger.info("%s: recorded as failed, %s", out, cause)
            no_frames(snapshots_out, failed_meta(sm.input.config, seed, status["exit_code"], cause))
            return
        mode = ["--from-deposit", sm.input.deposit]
    # the `yade:` block is read here, not passed as params: a params change would rerun the job, and
    # neither the launcher nor the print interval changes a packing
    yade = sm.config["yade"]
    missing = missing_launcher(yade)
    if missing:
        fail(missing)
    env = dict(os.environ, OMP_NUM_THREADS="1", **{PROGRESS_ENV: str(yade["progress_interval_s"])})
    env.pop(SNAPSHOTS_ENV, None)
    if snapshots_out:  # rule simulate_snapshots: the frames of the stages this job runs
        env[SNAPSHOTS_ENV] = json.dumps(snapshot_request(sm, snapshots_out, from_deposit="deposit" in sm.input.keys()))
    command = yade_command(yade, sm.input.scene, sm.input.config, seed, out, mode)
    logger.info("running %s", command)
    log_file = sys.stderr  # the job's log (start): YADE's output follows this line in it
    log_file.flush()
    yade_output = log_file.tell()
    code = run_yade(command, log_file, env)
    if code == 0 and Path(out).exists():
        if deposit_job:
            write_status(sm.output.status, {"status": "ok", "seed": seed})
        return
    if code in RECORDED_FAILURES:
        cause = last_message(log, yade_output)
        if deposit_job:
            Path(out).write_bytes(b"")  # the rule's output; the status says there is no packing
            write_status(sm.output.status, {"status": "failed", "seed": seed, "exit_code": code, "cause": cause})
            return
        record_failed_run(out, failed_meta(sm.input.config, seed, code, cause))
        no_frames(snapshots_out, failed_meta(sm.input.config, seed, code, cause))
        return
    message = last_message(log, yade_output)
    if code == 2 and "deposit" in sm.input.keys() and UNREADABLE in message:
        # a deposit the workflow's start could not see was corrupt (its saved state inside a whole
        # gzip stream, say): removed with its status, so the next run redoes its deposition
        for path in (sm.input.deposit, sm.input.deposit_status):
            Path(path).unlink(missing_ok=True)
        fail(f"{message}: removed with its status; run again to redo its deposition (log: {log})")
    fail(f"YADE exited with code {code} for seed {seed}: {message} (log: {log})")


main(snakemake)
