"""Progress on the console while a study runs (run.sh starts it beside Snakemake), and one line per
scene at the end.

    .venv/bin/python -m granular.io.progress watch results/<study> [--interval 30] [--since <epoch s>] [--parent <pid>]
    .venv/bin/python -m granular.io.progress summary results/<study>

`watch` reads the per-packing YADE logs, `<scene>/logs/simulate/<seed>.log` and
`deposits/<id>/logs/<seed>.log` (a Case 2 deposition, shared by the scenes of one deposition), every
`--interval` seconds and prints one line per packing still running: scene, seed, stage, a progress
estimate and the wall time. A log is running when it was written after `--since`, in the last
`STALE_S` seconds, and has no final line yet. The estimate comes from YADE's `[progress]` lines
(yade/stages.py) and the scene's thresholds (its `scene.json` or `deposition.json`):
- a deposition (and every stage that ends at rest): how far the kinetic energy ratio KE/(W·D) and
  the unbalanced force have come down, on a log scale, from their peak in this log to the rest
  thresholds (`equilibrium`), the smaller of the two: 0 % at the peak, 100 % at rest;
- a footing stopped at the first reach of 2a·p (`until_force`): the footing's force over 2a·p.
Nothing is printed when no packing runs, so Snakemake's own lines stay readable.

`summary` prints, per scene, the packings done and failed (`failed_runs.tsv`), their CPU time
(the Snakemake benchmarks of simulate) and where their logs are; the same for each Case 2
deposition; and where the report is."""

import argparse
import csv
import json
import math
import os
import re
import sys
import time
from pathlib import Path

from granular.io.benchmark import read_benchmark

STALE_S = 120.0  # a log not written for this long belongs to a job that is no longer running
PROGRESS = re.compile(r"^\[progress\] (.*)$")
# the last line of a YADE run that ended (yade/scene.py, guards.py) or of a job that failed
FINAL = re.compile(r"^\[scene\] (wrote|bad |guard tripped|not converged)|^Traceback|YADE exited with code")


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


def estimate(lines, eq, loading):
    """(stage, text) for the last [progress] line of a log, or None before the first one."""
    records = [fields(m.group(1)) for m in map(PROGRESS.match, lines) if m]
    if not records:
        return None
    last = records[-1]
    stage = str(last.get("stage", "?"))
    if stage == "footing" and loading.get("approach") == "until_force" and "footing_force/target" in last:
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


def running_logs(results, since, now):
    """(label, log, config file) of every packing log that looks like a running job."""
    found = []
    for log in sorted(results.glob("*/logs/simulate/*.log")):
        scene = log.parents[2].name
        found.append((f"{scene} seed {log.stem}", log, log.parents[2] / "scene.json"))
    for log in sorted(results.glob("deposits/*/logs/*.log")):
        if log.stem.isdigit():
            dep = log.parents[1]
            found.append((f"deposition {dep.name[:8]} seed {log.stem}", log, dep / "deposition.json"))
    out = []
    for label, log, cfg in found:
        try:
            mtime = log.stat().st_mtime
        except FileNotFoundError:  # removed by a rerun between the scan and now
            continue
        if mtime >= since and now - mtime <= STALE_S:
            out.append((label, log, cfg))
    return out


def report_lines(results, since, now=None):
    """The progress lines of one pass (module docstring)."""
    now = time.time() if now is None else now
    lines = []
    for label, log, cfg in running_logs(results, since, now):
        try:
            text = log.read_text(errors="replace").splitlines()
        except FileNotFoundError:
            continue
        if any(FINAL.search(line) for line in text if not line.startswith("[progress]")):
            continue
        started = log.stat().st_ctime if not text else None
        m = re.search(r"wall=([0-9.]+)s", next((x for x in reversed(text) if x.startswith("[progress]")), ""))
        wall = float(m.group(1)) if m else (now - started if started else 0.0)
        eq, loading = thresholds(cfg)
        est = estimate(text, eq, loading)
        stage, what = est if est else ("starting", "no progress line yet")
        lines.append(
            f"[progress {time.strftime('%H:%M:%S', time.localtime(now))}] {label}: {stage}, {what}, {wall / 60:.1f} min"
        )
    return lines


def watch(results, interval, since, parent=None):
    """Print a pass every `interval` s; return once `parent` (run.sh's pid) is gone, so a killed
    run.sh leaves no watcher behind."""
    while True:
        for line in report_lines(results, since):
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
