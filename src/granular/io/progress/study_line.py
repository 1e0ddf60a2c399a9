"""The study's line of the console progress, with the plan of the run (`progress_plan.json`,
written by the workflow when a run starts: workflow/rules/progress.smk), e.g.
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
Once every planned packing is done the line says so, once."""

import csv
import json
import math
import statistics
from pathlib import Path

from granular.io.benchmark import read_benchmark
from granular.io.progress.console_text import clock, cpu_amount, duration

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
PLAN = "progress_plan.json"  # results/<study>/, written by the workflow (workflow/rules/progress.smk)


class StudyLine:
    """The study's line of each pass of one `watch`: the plan of this run, the costs of its packings,
    the spread of each kind's wall times, and whether the study's end was printed."""

    def __init__(self, results, since, finished):
        self.results, self.since = Path(results), since
        self.finished = finished  # logs.FinishedLogs, shared with the watcher
        self.spread = {}  # kind -> standard deviation of its finished packings' wall times
        self.said_done = False

    def plan(self):
        try:
            plan = json.loads((self.results / PLAN).read_text())
        except (OSError, ValueError):
            return None
        return plan if plan.get("written", 0.0) >= self.since - 1.0 else None

    def line(self, running, now, slots):
        """The study's line (module docstring), or None without a plan of this run or once said; slots:
        the most packings seen running at once (the cores)."""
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
            if cost is None and self.finished.ended_ok(log):  # YADE is done, its job not yet: YADE's own CPU
                cost = (self.finished.last_record(log).get("cpu", 0.0), None)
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
        wall_left = max(left_wall / slots, longest)
        note = f"; {', '.join(sorted(trend))} from the running packings' trend" if trend else ""
        note += f"; prior cost for {', '.join(priors)}" if priors else ""
        note += f" at this run's speed (×{speed:.2g})" if priors and speed else ""
        note += f"; first guess for {', '.join(guessed)}, scaled by N" if guessed else ""
        return (
            f"[progress {clock(now)}] {math.floor(100 * done_cpu / total)} % of the study's CPU ({cpu_amount(done_cpu)} of "
            f"{cpu_amount(total)}; {counts}{note}), ~{duration(wall_left)} left on {slots} "
            f"core{'s' if slots > 1 else ''}"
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
            last = self.finished.last_record(log)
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
