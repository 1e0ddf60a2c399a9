"""Progress on the console while a study runs (run.sh starts it beside Snakemake), with the time left,
and one line per scene at the end.

    .venv/bin/python -m granular.io.progress watch results/<study> [--interval 30] [--since <epoch s>] [--parent <pid>]
    .venv/bin/python -m granular.io.progress summary results/<study>

`watch` reads the per-packing YADE logs, `<scene>/logs/simulate/<seed>.log` and
`deposits/<id>/logs/<seed>.log` (a Case 2 deposition, shared by the scenes of one deposition), every
`--interval` seconds and prints one line per packing still running: scene, seed, stage, a progress
estimate, the wall time and the time left. A log is running when it was written after `--since`, in
the last `STALE_S` seconds, and has no final line yet. The progress comes from YADE's `[progress]`
lines (yade/stages.py: the stage, its step count `stage_iter`, wall and CPU time; one line at the end
of each stage) and the scene's thresholds (its `scene.json` or `deposition.json`):
- a deposition (and every stage that ends at rest): how far the kinetic energy ratio KE/(W·D) and
  the unbalanced force have come down, on a log scale, from their peak in this log to the rest
  thresholds (`equilibrium`), the smaller of the two: 0 % at the peak, 100 % at rest;
- a footing stopped at the first reach of 2a·p (`until_force`): the footing's force over 2a·p.

The time left of a packing (`packing_left`), in wall seconds:
- from the earlier packings of the same kind (a scene's simulate jobs, a deposition's deposit jobs)
  that ended ok in this study: as many steps of the running stage as the longest of them took, less
  the steps done, at this packing's steps per second over the later half of the stage, plus the
  median wall time of their later stages (scaled by this packing's speed against theirs). Their step
  counts come from their logs' last line of each stage. The longest, not the median: identical
  scenes of other seeds take from 1 to 2 times as many steps, and an estimate that assumes the
  longer one falls as the packing runs instead of rising once it has passed the median;
- else, or when this packing has already run more steps than any earlier one, from its own trend:
  with a fraction f of the stage done (the largest so far) after e seconds in it, e·(1 − f)/f (later
  stages still from earlier packings when there are some). Before f reaches MIN_FRACTION it is
  unknown.

With the plan of the run (`progress_plan.json`, written by the workflow when a run starts:
workflow/rules/progress.smk) it also prints one line for the study (`Watcher.study_line`), e.g.
`[progress 10:41:12] 37 % of the study's CPU (52 CPU-min of 140 CPU-min; 9 of 33 packings done, 2 running), ~41 min left on 2 cores`:
- what a packing costs, (CPU s, wall s): a finished one's CPU is its Snakemake benchmark
  (`cpu_time`), the planning table's measure (tables/planning.csv: the CPU of a scene's simulate jobs
  per packing), and its wall time the time from the job's launch of YADE (the job's log records it)
  to the log's last line; one not yet finished costs the mean of the finished ones of its kind in
  this study (earlier runs' benchmarks too), else the cost per packing of the study's planning table
  from an earlier run, else the projected cost of the running ones of its kind (so far plus their
  time left; the line says so), else a prior: the CPU per grain that a deposition, a packing or a
  footing on a deposit took in the default run on the 2-core VM (`PRIOR_CPU_S_PER_GRAIN`, by the
  plan's `cost_class`), times its grains, times this run's speed (the known kinds' cost over their
  priors; the line says "prior cost for ... at this run's speed (×f)"); a plan without
  classes gets a first guess instead, the kinds known so far per grain (the line says so too);
- the CPU done: the finished packings' and the running ones' so far (YADE's `cpu=`); left: the
  pending packings' cost and the running ones' time left at their CPU per wall second;
- the time left: the running packings' time left and the pending ones' wall cost (their mean plus
  one standard deviation of their sum, √n·SD of the finished ones, PRIOR_CV·mean before three have
  ended: an upper estimate, like the
  running packings' steps of the longest one, so that it falls as the run goes instead of rising
  each time a slow packing ends) over the cores, and at least the longest running packing's. The cores are the most packings seen running at
  once. It is wall time, not CPU time, because that is what the cores spend on a packing when the
  machine has other work (this VM's YADE got a tenth of a core at times).
Nothing is printed when no packing runs and no plan is pending, so Snakemake's own lines stay
readable; once every planned packing is done the study line says so, once.

`summary` prints, per scene, the packings done and failed (`failed_runs.tsv`), their CPU time
(the Snakemake benchmarks of simulate) and where their logs are; the same for each Case 2
deposition; and where the report is."""

import argparse
import csv
import json
import math
import os
import re
import statistics
import sys
import time
from pathlib import Path

from granular.io.benchmark import read_benchmark
from granular.scene import until_force

STALE_S = 120.0  # a log not written for this long belongs to a job that is no longer running
MIN_FRACTION = 0.05  # below this fraction of a stage done, its own trend says nothing yet
# The spread of a scene's packings' costs before three have ended: identical scenes of other seeds
# take 1 to 2.4 times the fewest steps (smoke case1 7 600-14 400, the default Case 2 depositions
# 111 000-269 000), a coefficient of variation of about 0.4
PRIOR_CV = 0.4
# What a packing costs before any of its kind has run here, per grain, by what the job runs (the
# plan's cost_class): the default config's run from a fresh clone on this 2-core VM, 2026-12-21
# (docs/measurements/default-run.md, "How long ./run.sh takes here"): 8 Case 2 depositions to rest 103 CPU-min, 16 Case 1
# packings 26 CPU-min, all at N = 5000; a held footing on a deposit 33 ± 7 CPU-s
# (docs/measurements/case2-protocol-study.md). Without it the first guess scaled a running
# deposition's cost to every kind, and a fresh clone's default run read ~6 h left for ~1.3 h.
PRIOR_CPU_S_PER_GRAIN = {"deposit": 103 * 60 / 8 / 5000, "packing": 26 * 60 / 16 / 5000, "footing": 33 / 5000}
RATE_LINES = 6  # a packing's steps per second: over its stage's last this many progress lines
PLAN = "progress_plan.json"  # results/<study>/, written by the workflow (workflow/rules/progress.smk)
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


def finite(values):
    return [v for v in values if isinstance(v, float) and math.isfinite(v)] or [0.0]


def log_fraction(peak, value, threshold):
    """Where value lies between peak (0) and threshold (1) on a log scale, clipped to [0, 1]."""
    if not math.isfinite(value) or value > peak:
        return 0.0
    if not (peak > 0 and value > 0 and threshold > 0) or peak <= threshold:
        return 1.0 if value <= threshold else 0.0
    return min(1.0, max(0.0, math.log(peak / value) / math.log(peak / threshold)))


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


def stage_fraction(same, eq, loading):
    """The fraction of the running stage done at each of its records `same` (module docstring)."""
    out = []
    ke_peak = unb_peak = 0.0
    for r in same:
        if r.get("stage") == "footing" and until_force(loading.get("approach")) and "footing_force/target" in r:
            out.append(min(1.0, max(0.0, r["footing_force/target"])))
            continue
        ke_peak = max(ke_peak, *finite([r.get("ke_ratio")]))
        unb_peak = max(unb_peak, *finite([r.get("unbalanced")]))
        out.append(
            min(
                log_fraction(ke_peak, r.get("ke_ratio", 0.0), eq["kinetic_energy"]),
                log_fraction(unb_peak, r.get("unbalanced", 0.0), eq["unbalanced_force"]),
            )
        )
    return out


def estimate(lines, eq, loading):
    """(stage, text) for the last [progress] line of a log, or None before the first one."""
    records = progress_records(lines)
    if not records:
        return None
    last = records[-1]
    stage = str(last.get("stage", "?"))
    if stage == "footing" and until_force(loading.get("approach")) and "footing_force/target" in last:
        ratio = last["footing_force/target"]
        return stage, f"force {ratio:.2f} of 2a·p, settlement {1e3 * last.get('settlement', 0.0):.1f} mm"
    same = [r for r in records if r.get("stage") == stage]
    ke_peak = max(finite(r.get("ke_ratio") for r in same))
    unb_peak = max(finite(r.get("unbalanced") for r in same))
    done = min(
        log_fraction(ke_peak, last.get("ke_ratio", 0.0), eq["kinetic_energy"]),
        log_fraction(unb_peak, last.get("unbalanced", 0.0), eq["unbalanced_force"]),
    )
    extra = ""
    if "footing_force/target" in last:
        extra = f", force {last['footing_force/target']:.2f} of 2a·p"
    return stage, (
        f"~{100 * done:.0f} % to rest (KE/(W·D) {last.get('ke_ratio', float('nan')):.1e} → "
        f"{eq['kinetic_energy']:.0e}, unbalanced {last.get('unbalanced', float('nan')):.2g} → "
        f"{eq['unbalanced_force']:g}){extra}"
    )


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


def history_of(finished):
    """{stage: {"steps": [...], "wall": [...], "rate": [...]}, "order": [stage, ...]} of the finished
    logs of one kind (lists of their stage_runs)."""
    hist = {"order": []}
    for runs in finished:
        for stage, steps, wall in runs:
            entry = hist.setdefault(stage, {"steps": [], "wall": [], "rate": []})
            entry["steps"].append(steps)
            entry["wall"].append(wall)
            if wall > 0 and steps > 0:
                entry["rate"].append(steps / wall)
            if stage not in hist["order"]:
                hist["order"].append(stage)
    return hist


def packing_left(records, eq, loading, hist=None):
    """(wall seconds left or None, how) of a running packing from its progress records (this
    attempt's) and the history of its kind (history_of; module docstring)."""
    if not records:
        return None, "no progress line yet"
    hist = hist or {"order": []}
    last = records[-1]
    stage = str(last.get("stage", "?"))
    runs = stage_runs(records[:-1]) if len(records) > 1 else []
    done_before = [r for r in runs if r[0] != stage]
    stage_start = sum(w for _, _, w in done_before)
    same = [r for r in records if r.get("stage") == stage and r.get("wall", 0.0) >= stage_start]
    steps = last.get("stage_iter")
    elapsed = last.get("wall", 0.0) - stage_start
    rate = None  # steps per wall second, over the later half of the stage's lines, once it has RATE_LINES
    window = same[-max(RATE_LINES, len(same) // 2) :]
    if steps is not None and len(window) >= RATE_LINES and window[-1]["wall"] > window[0]["wall"]:
        rate = (window[-1]["stage_iter"] - window[0]["stage_iter"]) / (window[-1]["wall"] - window[0]["wall"])
    # the later stages, from the earlier packings, at this packing's speed against theirs
    order = hist["order"]
    later = order[order.index(stage) + 1 :] if stage in order else []
    speed = 1.0
    if rate and stage in hist and hist[stage]["rate"]:
        speed = rate / statistics.median(hist[stage]["rate"])
    later_s = sum(statistics.median(hist[s]["wall"]) for s in later if hist[s]["wall"]) / (speed or 1.0)
    n = len(hist[stage]["steps"]) if stage in hist else 0
    if n and rate and rate > 0 and steps is not None:
        # as many steps as the longest earlier packing: an estimate that falls as the packing runs
        # (identical scenes of other seeds took 7 600 to 14 400 steps in the smoke run)
        target = max(hist[stage]["steps"])
        if steps < target:
            return (target - steps) / rate + later_s, f"steps of {n} earlier packing{'s' if n > 1 else ''}"
    fraction = max(stage_fraction(same, eq, loading) or [0.0])
    if fraction >= 1.0:
        return later_s, "stage done" if not later else f"later stages of {n} earlier packings"
    if fraction < MIN_FRACTION or elapsed <= 0:
        return None, "too early to tell"
    left = elapsed * (1 - fraction) / fraction + later_s
    return left, "its own trend" + (", later stages of earlier packings" if later_s else "")


def duration(seconds, unit=""):
    """A time for the console: '45 s', '2.5 min', '12 min', '2.4 h' (unit "CPU-": '45 CPU-s', …)."""
    if seconds < 90:
        return f"{seconds:.0f} {unit}s"
    if seconds < 10 * 60:
        return f"{seconds / 60:.1f} {unit}min"
    if seconds < 90 * 60:
        return f"{seconds / 60:.0f} {unit}min"
    return f"{seconds / 3600:.1f} {unit}h"


def cpu_amount(seconds):
    return duration(seconds, "CPU-")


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


class Watcher:
    """The passes of one `watch`: the finished logs' step counts (read once each), the most
    packings seen running at once, and whether the study's end was printed."""

    def __init__(self, results, since):
        self.results, self.since = Path(results), since
        self.finished = {}  # log path -> (mtime, stage_runs or None when it did not end ok, [last record])
        self.first_seen = {}  # log path -> when a pass first saw it running
        self.spread = {}  # kind -> standard deviation of its finished packings' wall times
        self.slots = 1
        self.said_done = False

    def history(self, kind_logs):
        return history_of([runs for runs in map(self.finished_runs, kind_logs) if runs])

    def running(self, now):
        """[{kind, log, label, stage, what, wall, cpu, cpu_per_wall, left, how}] of the packings running
        now (wall and cpu: YADE's so far; before its first progress line, since the watcher saw the log)."""
        logs = job_logs(self.results)
        by_kind = {}
        for kind, _, log, _ in logs:
            by_kind.setdefault(kind, []).append(log)
        kind_of = {log: kind for kind, _, log, _ in logs}
        histories = {}  # kind -> history of its packings that ended ok (a running one has not)
        out = []
        for label, log, cfg in running_logs(self.results, self.since, now):
            lines = read_lines(log)
            if lines is None or ended(lines):
                continue
            kind = kind_of[log]
            mine = attempt(lines)
            records = progress_records(mine)
            eq, loading = thresholds(cfg)
            if kind not in histories:
                histories[kind] = self.history([p for p in by_kind[kind] if self.ended_ok(p)])
            left, how = packing_left(records, eq, loading, histories[kind])
            last = records[-1] if records else {}
            self.first_seen.setdefault(log, now)
            wall = now - launched(lines, self.first_seen[log])  # the job's, from YADE's launch
            cpu = last.get("cpu", 0.0)
            est = estimate(mine, eq, loading)
            stage, what = est if est else ("starting", "no progress line yet")
            out.append(
                {
                    "kind": kind,
                    "log": log,
                    "label": label,
                    "stage": stage,
                    "what": what,
                    "wall": wall,
                    "cpu": cpu,
                    "cpu_per_wall": cpu / wall if cpu > 0 and wall > 0 else None,
                    "left": left,
                    "how": how,
                }
            )
        self.slots = max(self.slots, len(out))
        return out

    def ended_ok(self, log):
        """Whether the log's last YADE run wrote its output (read once per version of the file)."""
        return bool(self.finished_runs(log))

    def finished_runs(self, log):
        """stage_runs of the log's last YADE run if it ended ok, else None (cached by mtime)."""
        try:
            mtime = log.stat().st_mtime
        except FileNotFoundError:
            return None
        cached = self.finished.get(log)
        if cached is None or cached[0] != mtime:
            lines = read_lines(log) or []
            mine = attempt(lines)
            records = progress_records(mine) if any(OK.match(line) for line in mine) else []
            last = dict(records[-1]) if records else {}
            if "wall" in last:  # the job's wall time from YADE's launch to its last line
                last["job_wall"] = mtime - launched(lines, mtime - last["wall"])
            cached = (mtime, stage_runs(records) if records else None, last)
            self.finished[log] = cached
        return cached[1]

    def last_record(self, log):
        """The last progress record of a log that ended ok, with job_wall ({} otherwise)."""
        return self.finished[log][2] if self.finished_runs(log) else {}

    def plan(self):
        try:
            plan = json.loads((self.results / PLAN).read_text())
        except (OSError, ValueError):
            return None
        return plan if plan.get("written", 0.0) >= self.since - 1.0 else None

    def study_line(self, running, now):
        """The study's line (module docstring), or None without a plan of this run or once said."""
        plan = self.plan()
        if plan is None:
            return None
        jobs = {self.results / j["log"]: j for j in plan["jobs"]}
        for r in running:  # an adaptive scene's later batches are not in the plan
            log = str(r["log"].relative_to(self.results))
            jobs.setdefault(r["log"], {"kind": r["kind"], "log": log, "benchmark": None, "n_particles": None})
        by_log = {r["log"]: r for r in running}
        measured = self.measured_costs(jobs)
        cpu_per_wall = statistics.mean([r["cpu_per_wall"] for r in running if r["cpu_per_wall"]] or [1.0])
        for r in running:
            r["cpu_per_wall"] = r["cpu_per_wall"] or cpu_per_wall
        done_cpu = left_cpu = left_wall = 0.0
        n_done = 0
        pending = {}  # kind -> packings not started
        unestimated = []  # (kind, CPU so far, wall so far) of running packings without a time left
        projected = {}  # kind -> [(CPU, wall)] the running packings' projected costs
        for log, job in jobs.items():
            if log in by_log:
                r = by_log[log]
                done_cpu += r["cpu"]
                if r["left"] is not None:
                    left_wall += r["left"]
                    left_cpu += r["left"] * r["cpu_per_wall"]
                    total_wall = r["wall"] + r["left"]
                    projected.setdefault(job["kind"], []).append((total_wall * r["cpu_per_wall"], total_wall))
                else:
                    unestimated.append((job["kind"], r["cpu"], r["wall"]))
                continue
            cost = self.benchmark(job)
            if cost is None and self.ended_ok(log):  # YADE is done, its job not yet: YADE's own CPU
                cost = (self.last_record(log).get("cpu", 0.0), None)
            if cost is not None:
                done_cpu += cost[0]
                n_done += 1
            else:
                pending[job["kind"]] = pending.get(job["kind"], 0) + 1
        counts = f"{n_done} of {len(jobs)} packings done, {len(running)} running"
        if n_done == len(jobs):
            if self.said_done:
                return None
            self.said_done = True
            return (
                f"[progress {clock(now)}] 100 % of the study's CPU ({cpu_amount(done_cpu)}; {counts}), simulations done"
            )
        planning = {k: (cpu, cpu / cpu_per_wall) for k, cpu in self.planning_costs().items()}
        running_costs = {k: tuple(map(statistics.mean, zip(*v, strict=True))) for k, v in projected.items()}
        needed = set(pending) | {kind for kind, _, _ in unestimated}
        costs, guessed = {}, []
        for kind in needed | set(measured) | set(running_costs):
            for source in (measured, planning, running_costs):
                if source.get(kind):
                    costs[kind] = source[kind]
                    break
        # no packing of the kind has ended yet: its cost is the running ones' own trend
        trend = {r["kind"] for r in running if r["kind"] not in measured and r["kind"] not in planning}
        n_of = {j["kind"]: j.get("n_particles") for j in jobs.values() if j.get("n_particles")}
        class_of = {j["kind"]: j.get("cost_class") for j in jobs.values() if j.get("cost_class")}
        priors = []
        speed = self.speed(costs, n_of, class_of)
        for kind in sorted(needed - set(costs)):
            if kind in n_of and class_of.get(kind) in PRIOR_CPU_S_PER_GRAIN:
                cpu = PRIOR_CPU_S_PER_GRAIN[class_of[kind]] * n_of[kind] * (speed or 1.0)
                costs[kind] = (cpu, cpu / cpu_per_wall)
                priors.append(kind)
        known = [(costs[k], n_of[k]) for k in costs if k in n_of and k not in priors]
        for kind in sorted(needed - set(costs)):  # a plan without cost classes (written by an older workflow)
            if not known or kind not in n_of:
                return f"[progress {clock(now)}] {counts}; time left not known yet (no cost per packing of {kind})"
            costs[kind] = tuple(statistics.mean(c[i] / n for c, n in known) * n_of[kind] for i in (0, 1))
            guessed.append(kind)
        for kind, count in pending.items():
            left_cpu += count * costs[kind][0]
            # an upper estimate, one standard deviation of their sum above its mean, so that a
            # packing that ends slower than the mean does not raise the time left
            left_wall += count * costs[kind][1] + math.sqrt(count) * self.spread.get(kind, 0.0)
        for kind, cpu, wall in unestimated:
            left_cpu += max(0.0, costs[kind][0] - cpu)
            left_wall += max(0.0, costs[kind][1] - wall)
        total = done_cpu + left_cpu
        longest = max([r["left"] for r in running if r["left"] is not None] or [0.0])
        wall_left = max(left_wall / self.slots, longest)
        note = f"; {', '.join(sorted(trend))} from the running packings' trend" if trend else ""
        note += f"; prior cost for {', '.join(priors)}" if priors else ""
        note += f" at this run's speed (×{speed:.2g})" if priors and speed else ""
        note += f"; first guess for {', '.join(guessed)}, scaled by N" if guessed else ""
        return (
            f"[progress {clock(now)}] {math.floor(100 * done_cpu / total)} % of the study's CPU ({cpu_amount(done_cpu)} of "
            f"{cpu_amount(total)}; {counts}{note}), ~{duration(wall_left)} left on {self.slots} "
            f"core{'s' if self.slots > 1 else ''}"
        )

    @staticmethod
    def speed(costs, n_of, class_of):
        """This run's CPU per packing over the priors' (PRIOR_CPU_S_PER_GRAIN) for the kinds whose cost
        is known (measured, planned or the running ones' trend) and that have a prior: the factor the
        pending kinds' priors are scaled by, since a step's cost moves 3-5x with the host's load (the
        default run took 140 CPU-min on 2026-12-21, 41 on 2026-12-24). None without such a kind."""
        basis = [k for k in costs if k in n_of and class_of.get(k) in PRIOR_CPU_S_PER_GRAIN]
        prior = sum(PRIOR_CPU_S_PER_GRAIN[class_of[k]] * n_of[k] for k in basis)
        return sum(costs[k][0] for k in basis) / prior if basis and prior > 0 else None

    def benchmark(self, job):
        """(CPU s, wall s) of a finished job (its benchmark), or None while it has none."""
        if not job.get("benchmark"):
            return None
        try:
            timing = read_benchmark(self.results / job["benchmark"])
        except (OSError, KeyError, ValueError):
            return None
        cost = (timing["cpu_s"], timing["wall_s"])
        return cost if all(map(math.isfinite, cost)) else None

    def measured_costs(self, jobs):
        """{kind: (mean CPU s, mean wall s) of its finished jobs}. CPU: their benchmarks (every
        benchmark file of the kind, earlier runs' too), until the first is written YADE's own. Wall:
        from the job's launch of YADE to its log's last line, the clock the running packings are
        timed by (a job's start before the launch is left out, a few seconds), else the benchmarks'."""
        folders, ended = {}, {}
        for log, job in jobs.items():
            if job.get("benchmark"):
                folders.setdefault(job["kind"], set()).add((self.results / job["benchmark"]).parent)
            last = self.last_record(log)
            if "job_wall" in last:
                ended.setdefault(job["kind"], []).append((last.get("cpu", 0.0), last["job_wall"]))
        out = {}
        for kind in set(folders) | set(ended):
            bench = [self.benchmark({"benchmark": p}) for d in folders.get(kind, ()) for p in sorted(d.glob("*.tsv"))]
            bench = [c for c in bench if c is not None]
            cpu = [c for c, _ in bench] or [c for c, _ in ended.get(kind, [])]
            wall = [w for _, w in ended.get(kind, [])] or [w for _, w in bench]
            if cpu and wall:
                mean = statistics.mean(wall)
                self.spread[kind] = statistics.stdev(wall) if len(wall) >= 3 else PRIOR_CV * mean
                out[kind] = (statistics.mean(cpu), statistics.mean(wall))
        return out

    def planning_costs(self):
        """{scene: cpu_s_per_packing} of the study's planning table from an earlier run, if any."""
        out = {}
        try:
            with open(self.results / "tables" / "planning.csv") as f:
                for row in csv.DictReader(f):
                    try:
                        cost = float(row["cpu_s_per_packing"])
                    except (KeyError, ValueError):
                        continue
                    if math.isfinite(cost) and cost > 0:
                        out[row["scene"]] = cost
        except OSError:
            pass
        return out

    def lines(self, now=None):
        """The lines of one pass: one per running packing, then the study's."""
        now = time.time() if now is None else now
        running = self.running(now)
        out = [
            f"[progress {clock(now)}] {r['label']}: {r['stage']}, {r['what']}, {r['wall'] / 60:.1f} min, "
            + (f"~{duration(r['left'])} left ({r['how']})" if r["left"] is not None else f"time left: {r['how']}")
            for r in running
        ]
        study = self.study_line(running, now)
        return out + ([study] if study else [])


def clock(now):
    return time.strftime("%H:%M:%S", time.localtime(now))


def report_lines(results, since, now=None):
    """The progress lines of one pass (module docstring), by a watcher that has seen no earlier pass."""
    return Watcher(results, since).lines(now)


def watch(results, interval, since, parent=None):
    """Print a pass every `interval` s; return once `parent` (run.sh's pid) is gone, so a killed
    run.sh leaves no watcher behind."""
    watcher = Watcher(results, since)
    while True:
        for line in watcher.lines():
            print(line, file=sys.stderr, flush=True)
        for _ in range(max(1, round(interval))):
            if parent is not None and os.getppid() != parent:
                return
            time.sleep(min(1.0, interval))


def cpu_seconds(paths):
    """CPU seconds of Snakemake benchmark files (granular.io.benchmark; an empty or vanished one adds 0)."""
    total = 0.0
    for path in paths:
        try:
            cpu = read_benchmark(path)["cpu_s"]
        except OSError:
            continue
        total += cpu if math.isfinite(cpu) else 0.0
    return total


def summary_lines(results):
    """One line per scene: packings done / failed, CPU time, where its outputs are."""
    lines = []
    for scene_json in sorted(results.glob("*/scene.json")):
        scene = scene_json.parent
        runs = sorted(scene.glob("runs/[0-9]*.npz"))
        failed = []
        if (scene / "failed_runs.tsv").exists():
            with open(scene / "failed_runs.tsv") as f:
                failed = [r["seed"] for r in csv.DictReader(f, delimiter="\t")]
        cpu = cpu_seconds(scene.glob("benchmarks/simulate/*.tsv"))
        lines.append(
            f"[summary] {scene.name}: {len(runs) - len(failed)} packings done, {len(failed)} failed"
            f"{' (seeds ' + ', '.join(failed) + ')' if failed else ''}, {cpu / 60:.1f} CPU-min; "
            f"logs {scene / 'logs'}"
        )
    for dep in sorted(results.glob("deposits/*/deposition.json")):
        statuses = []
        for path in dep.parent.glob("[0-9]*.json"):
            try:
                statuses.append(json.loads(path.read_text()).get("status"))
            except (OSError, ValueError):
                statuses.append("unreadable")
        cpu = cpu_seconds(dep.parent.glob("benchmarks/*.tsv"))
        lines.append(
            f"[summary] deposition {dep.parent.name} (Case 2, shared by the scenes of one deposition): "
            f"{statuses.count('ok')} deposited, {len(statuses) - statuses.count('ok')} failed, "
            f"{cpu / 60:.1f} CPU-min; logs {dep.parent / 'logs'}"
        )
    report = results / "report.html"
    lines.append(f"[summary] report: {report}" + ("" if report.exists() else " (not built yet)"))
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mode", choices=("watch", "summary"))
    ap.add_argument("results", type=Path)
    ap.add_argument("--interval", type=float, default=30.0)
    ap.add_argument("--since", type=float, default=None, help="epoch seconds: ignore logs older than this")
    ap.add_argument("--parent", type=int, default=None, help="stop when this process (run.sh) is gone")
    args = ap.parse_args(argv)
    if args.mode == "watch":
        watch(args.results, args.interval, time.time() if args.since is None else args.since, args.parent)
    else:
        print("\n".join(summary_lines(args.results)))


if __name__ == "__main__":
    main()
