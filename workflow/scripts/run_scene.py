"""Run one YADE scene for one seed (rule `simulate`).

The scene's exit code decides what happens (yade/FORMAT.md):
0 → the scene wrote the run file; 3 (guard) or 4 (not converged) → the run is recorded as failed in a
run file with status "failed" and the cause, so the ensemble goes on and the run is not retried;
anything else (bad config, crash, kill) → this job fails, and Snakemake's `retries` try it again.
"""
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from granular.runfile import FORMAT_VERSION, write_failed_run  # noqa: E402

RECORDED_FAILURES = {3: "guard", 4: "not converged"}


def yade_command(params, scene_json, seed, out):
    command = [params.yade, "-n", "-x", "-j1", params.scene_script, scene_json, str(seed), out]
    if params.isolate_network:
        command = ["unshare", "--net", "--map-root-user"] + command
    return command


def config_hash(scene):
    """The run file's `config_hash` (yade/FORMAT.md, as yade/runfile.py computes it for a finished run):
    sha256 of the scene config's canonical JSON, so the gather can tell a failed run's config too."""
    return hashlib.sha256(json.dumps(scene, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def last_message(log_path):
    lines = [line.strip() for line in Path(log_path).read_text(errors="replace").splitlines() if line.strip()]
    return lines[-1] if lines else "no message"


def main(snakemake):
    out, log = snakemake.output.run, snakemake.log[0]
    seed = int(snakemake.wildcards.seed)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with open(log, "w") as log_file:
        code = subprocess.run(yade_command(snakemake.params, snakemake.input.config, seed, out),
                              stdout=log_file, stderr=subprocess.STDOUT, env=env).returncode
    if code == 0 and Path(out).exists():
        return
    if code in RECORDED_FAILURES:
        scene = json.loads(Path(snakemake.input.config).read_text())
        meta = {"format_version": FORMAT_VERSION, "status": "failed", "seed": seed, "scene": scene.get("name"),
                "config_hash": config_hash(scene), "exit_code": code, "kind": RECORDED_FAILURES[code], "cause": last_message(log)}
        tmp = f"{out}.tmp"
        with open(tmp, "wb") as f:
            write_failed_run(f, meta)
        os.replace(tmp, out)
        return
    sys.exit(f"YADE exited with code {code} for seed {seed}: {last_message(log)} (log: {log})")


main(snakemake)  # noqa: F821
