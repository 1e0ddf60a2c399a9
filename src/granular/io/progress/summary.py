"""`python -m granular.io.progress summary`: per scene, the packings done and failed
(`failed_runs.tsv`), their CPU time (the Snakemake benchmarks of simulate) and where their logs are;
the same for each Case 2 deposition; and where the report is."""

import csv
import json
import math

from granular.io.benchmark import read_benchmark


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
