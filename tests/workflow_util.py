"""Run the real Snakefile in a scratch directory (results land there, the repo stays clean)."""

import re
import subprocess
import sys
import time
from pathlib import Path

import yaml

from granular.config_files import load as load_config

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")


def snakemake_command(workdir, *args, profiles=(), configfile=None):
    """The command line that runs the repo's Snakefile in `workdir` with `args`, the given profiles
    (names under profiles/) and config file (last: --configfile takes every following word)."""
    command = [SNAKEMAKE, *args, "-s", str(REPO / "Snakefile"), "--directory", str(workdir)]
    for profile in profiles:
        command += ["--profile", str(REPO / "profiles" / profile)]
    if configfile:
        command += ["--configfile", str(configfile)]
    return command


def snakemake(workdir, *args, configfile=None, check=True, timeout=900):
    command = snakemake_command(workdir, "--cores", "2", "--rerun-incomplete", *args, configfile=configfile)
    result = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    if check and result.returncode != 0:
        raise AssertionError(
            f"snakemake {' '.join(args)} failed ({result.returncode}):\n"
            f"{result.stdout[-3000:]}\n{result.stderr[-6000:]}"
        )
    return result


def write_config(path, config):
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def smoke_config():
    """config/smoke.yaml with its scenes expanded from the small scenes (config/shared/small_scenes.yaml):
    every scene written out, for a test to change one key and write the config again."""
    return load_config(REPO / "config" / "smoke.yaml")


def study_config(study, n_particles, seeds=2):
    """A smoke-sized study: smoke's case1 scene only, `seeds` packings of `n_particles` grains."""
    config = smoke_config()
    config["study"] = study
    scene = config["scenes"]["case1"]
    scene["seeds"]["count"] = seeds
    scene["simulation"]["n_particles"] = n_particles
    config["scenes"] = {"case1": scene}
    return config


def run_sh(workdir, configfile, *args, timeout=900):
    """./run.sh --configfile <configfile> --directory <workdir> (the study and its report)."""
    command = [str(REPO / "run.sh"), "--configfile", str(configfile), "--directory", str(workdir), *args]
    result = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    if result.returncode != 0:
        raise AssertionError(f"run.sh failed ({result.returncode}):\n{result.stdout[-3000:]}\n{result.stderr[-6000:]}")
    return result


def file_states(directory):
    """{path relative to directory: (size, mtime_ns, sha256)} of every file under it. A file that
    vanishes during the scan (a temporary renamed to its target, say) is left out, not an error."""
    import hashlib

    states = {}
    for p in sorted(Path(directory).rglob("*")):
        try:
            if not p.is_file():
                continue
            before = p.stat()
            digest = hashlib.sha256(p.read_bytes()).hexdigest()
        except FileNotFoundError:
            continue
        states[str(p.relative_to(directory))] = (before.st_size, before.st_mtime_ns, digest)
    return states


def job_counts(dry_run_output):
    """{rule: count} from the 'Job stats' table of a dry run."""
    counts, in_table = {}, False
    for line in dry_run_output.splitlines():
        if line.startswith("Job stats"):
            in_table = True
            continue
        parts = line.split()
        if in_table and len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
        elif in_table and parts and parts[0] == "total":
            break
    return counts


RULE_WORDS = ("rule", "localrule", "checkpoint", "localcheckpoint")


def dry_run_jobs(dry_run_output):
    """The jobs a dry run lists: [{"rule", "wildcards": {name: value}, "resources": {name: value}}],
    one per "rule <name>:" / "localrule <name>:" block (checkpoints too)."""
    jobs, job = [], None
    for line in dry_run_output.splitlines():
        words = line.split()
        if len(words) == 2 and words[0] in RULE_WORDS and words[1].endswith(":"):
            job = {"rule": words[1][:-1], "wildcards": {}, "resources": {}}
            jobs.append(job)
        elif job is not None and line.startswith("    ") and ": " in line:
            field, _, value = line.strip().partition(": ")
            if field in ("wildcards", "resources"):
                job[field] = dict(item.split("=", 1) for item in value.split(", ") if "=" in item)
        elif not line.strip():
            job = None
    return jobs


def simulate_jobs_in_log(text, rule="simulate"):
    """({jobid: seed} of the `rule` jobs the log shows started, {jobids it shows finished})."""
    started = {
        int(m.group(1)): int(m.group(2))
        for m in re.finditer(
            rf"^(?:local)?rule {rule}:\n(?:    .*\n)*?    jobid: (\d+)\n(?:    .*\n)*?    wildcards: scene=\w+, seed=(\d+)",
            text,
            re.M,
        )
    }
    finished = {int(j) for j in re.findall(rf"^Finished jobid: (\d+) \(Rule: {rule}\)", text, re.M)}
    return started, {j for j in finished if j in started}


def group_members(pgid):
    """The live processes of process group `pgid` (a Snakemake started with start_new_session and what
    it started, which stay in its group)."""
    members = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] not in ("Z", "X"):
            members.add(int(stat.parent.name))
    return members


def wait_until(condition, timeout, interval=0.05):
    """condition() once it is true; its last (false) value after `timeout` s. A bound on a loaded
    machine, not a timing the test relies on: the test waits only as long as the condition needs."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value or time.monotonic() > deadline:
            return value
        time.sleep(interval)
