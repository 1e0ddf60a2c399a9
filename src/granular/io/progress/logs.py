"""The YADE logs of a study's packings as the console progress reads them (package docstring).

A log is running when it was written after `--since`, in the last `STALE_S` seconds, and has no
final line yet. Its `[progress]` lines (yade/stages.py: the stage, its step count `stage_iter`, wall
and CPU time; one line at the end of each stage) are its records; the scene's thresholds come from
its `scene.json` or `deposition.json`. A finished log is read once per version of the file
(FinishedLogs)."""

import json
import re
import time
from pathlib import Path

STALE_S = 120.0  # a log not written for this long belongs to a job that is no longer running
PROGRESS = re.compile(r"^\[progress\] (.*)$")
ANNOUNCE = re.compile(r"^\[scene\] \S+ seed=\S+ N=\S+ .*stages=(\[.*?\])")
# the last line of a YADE run that ended (yade/scene.py, guards.py) or of a job that failed
FINAL = re.compile(r"^\[scene\] (wrote|bad |guard tripped|not converged)|^Traceback|YADE exited with code")
OK = re.compile(r"^\[scene\] wrote ")
# the job's launch of YADE (workflow/scripts/run_scene.py logs it, local time): the job's clock
LAUNCH = re.compile(r"^(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d),(\d+) running \[")


def fields(line):
    """key=value pairs of one [progress] line, numbers as floats (units stripped; inf and nan kept)."""
    out = {}
    for key, value in re.findall(r"(\S+?)=(\S+)", line):
        try:
            out[key] = float(value)
            continue
        except ValueError:
            pass
        number = re.match(r"^[-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?", value)
        out[key] = float(number.group(0)) if number else value
    return out


def thresholds(config_path):
    """(equilibrium thresholds, loading block) of a scene.json / deposition.json (schema defaults if
    the file is not there yet)."""
    try:
        cfg = json.loads(Path(config_path).read_text())
    except (OSError, ValueError):
        cfg = {}
    eq = {"unbalanced_force": 0.01, "kinetic_energy": 1e-6} | cfg.get("equilibrium", {})
    return eq, cfg.get("loading") or {}


def attempt(lines):
    """The lines of the log's last YADE run (a retried job appends a new one to the same log)."""
    starts = [i for i, line in enumerate(lines) if ANNOUNCE.match(line)]
    return lines[starts[-1] :] if starts else lines


def progress_records(lines):
    return [fields(m.group(1)) for m in map(PROGRESS.match, lines) if m]


def stage_runs(records):
    """[(stage, steps, wall s)] of a log's stages in order: each stage's last record (the stage's
    step count `stage_iter`, and its wall time since the stage before it ended)."""
    out, previous_wall = [], 0.0
    for i, r in enumerate(records):
        if "stage_iter" not in r or "wall" not in r:
            continue
        following = records[i + 1] if i + 1 < len(records) else None
        if following is not None and following.get("stage") == r.get("stage"):
            continue
        out.append((str(r["stage"]), r["stage_iter"], r["wall"] - previous_wall))
        previous_wall = r["wall"]
    # a record after the stage's own last line (the run file's final line) repeats the last stage
    merged = []
    for stage, steps, wall in out:
        if merged and merged[-1][0] == stage:
            merged[-1] = (stage, max(steps, merged[-1][1]), merged[-1][2] + wall)
        else:
            merged.append((stage, steps, wall))
    return merged


def job_logs(results):
    """(kind, label, log, config file) of every packing log under results/<study>."""
    found = []
    for log in sorted(results.glob("*/logs/simulate/*.log")):
        scene = log.parents[2].name
        found.append((scene, f"{scene} seed {log.stem}", log, log.parents[2] / "scene.json"))
    for log in sorted(results.glob("deposits/*/logs/*.log")):
        if log.stem.isdigit():
            dep = log.parents[1]
            kind = f"deposition {dep.name[:8]}"
            found.append((kind, f"{kind} seed {log.stem}", log, dep / "deposition.json"))
    return found


def running_logs(results, since, now):
    """(label, log, config file) of every packing log that looks like a running job."""
    out = []
    for _, label, log, cfg in job_logs(results):
        try:
            mtime = log.stat().st_mtime
        except FileNotFoundError:  # removed by a rerun between the scan and now
            continue
        if mtime >= since and now - mtime <= STALE_S:
            out.append((label, log, cfg))
    return out


def read_lines(path):
    try:
        return path.read_text(errors="replace").splitlines()
    except FileNotFoundError:
        return None


def launched(lines, default):
    """When the job launched YADE (epoch s; its last attempt's), or `default` before the log says."""
    for line in reversed(lines):
        m = LAUNCH.match(line)
        if m:
            return time.mktime(time.strptime(m.group(1), "%Y-%m-%d %H:%M:%S")) + float("0." + m.group(2))
    return default


def ended(lines):
    return any(FINAL.search(line) for line in lines if not line.startswith("[progress]"))


class FinishedLogs:
    """The logs whose last YADE run ended ok, each read once per version of the file: its stages
    (stage_runs) and its last progress record, with the job's wall time."""

    def __init__(self):
        self.cache = {}  # log path -> (mtime, stage_runs or None when it did not end ok, last record)

    def ended_ok(self, log):
        """Whether the log's last YADE run wrote its output (read once per version of the file)."""
        return bool(self.runs(log))

    def runs(self, log):
        """stage_runs of the log's last YADE run if it ended ok, else None (cached by mtime)."""
        try:
            mtime = log.stat().st_mtime
        except FileNotFoundError:
            return None
        cached = self.cache.get(log)
        if cached is None or cached[0] != mtime:
            lines = read_lines(log) or []
            mine = attempt(lines)
            records = progress_records(mine) if any(OK.match(line) for line in mine) else []
            last = dict(records[-1]) if records else {}
            if "wall" in last:  # the job's wall time from YADE's launch to its last line
                last["job_wall"] = mtime - launched(lines, mtime - last["wall"])
            cached = (mtime, stage_runs(records) if records else None, last)
            self.cache[log] = cached
        return cached[1]

    def last_record(self, log):
        """The last progress record of a log that ended ok, with job_wall ({} otherwise)."""
        return self.cache[log][2] if self.runs(log) else {}
