"""The decision trail of an adaptive ensemble: what each batch's decision saw and said,
the CPU time spent up to it, and the relative SE after every run, for summary.json, the report's
table and its figure (target_figures)."""

import math

import numpy as np

from granular.stats import stopping


def cumulative_cpu(cpu_s):
    """Cumulative CPU-s after each run (a run without a benchmark time counts 0)."""
    return np.cumsum(np.nan_to_num(np.asarray(cpu_s, float)))


def scene_trail(decisions, runs, cpu_s):
    """decisions: the scene's batch decisions in batch order (stopping.decide); runs: the final
    ensemble's run records in seed order (stopping.runs_from_dataset); cpu_s: each run's simulate
    CPU-s (its Snakemake benchmark), same order."""
    last = decisions[-1]
    if len(runs) != last["n_runs"]:
        raise ValueError(f"the ensemble holds {len(runs)} runs, the last decision counted {last['n_runs']}")
    cum = cumulative_cpu(cpu_s)
    batches = []
    for d in decisions:
        batches.append(
            {
                "batch": d["batch"],
                "n_runs": d["n_runs"],
                "n_ok": d["n_ok"],
                "n_failed": d["n_failed"],
                "cpu_s": float(cum[d["n_runs"] - 1]),
                "worst": d["worst"],
                "stop": d["stop"],
                "reason": d["reason"],
                "next_batch": d["next_batch"],
                "quantities": d["quantities"],
            }
        )
    running = {}
    for q in last["quantities"]:
        values = stopping.packing_values(runs, q["point"], q["component"])
        running[f"{q['point']} {q['component']}"] = stopping.running_relative_se(values).tolist()
    return {
        "target": last["target"],
        "stopped": {
            "batches": len(decisions),
            "n_runs": last["n_runs"],
            "n_ok": last["n_ok"],
            "n_failed": last["n_failed"],
            "failed_seeds": last["failed_seeds"],
            "reason": last["reason"],
            "worst": last["worst"],
            "cpu_s": float(cum[-1]) if len(cum) else math.nan,
        },
        "batches": batches,
        "running_relative_se": running,
        "cumulative_cpu_s": cum.tolist(),
    }


def trail_rows(trail):
    """One table row per (batch, quantity)."""
    rows = []
    target = trail["target"]
    for b in trail["batches"]:
        for q in b["quantities"]:
            rows.append(
                {
                    "batch": b["batch"],
                    "M": b["n_runs"],
                    "n_ok": b["n_ok"],
                    "n_failed": b["n_failed"],
                    "cpu_hours": b["cpu_s"] / 3600.0,
                    "point": q["point"],
                    "pooled_with_mirror": q["pooled"],
                    "component": q["component"],
                    "mean": q["mean"],
                    "standard_error": q["standard_error"],
                    "relative_se": q["relative_se"],
                    "target_relative_se": target["relative_se"],
                    "met": q["met"],
                    "projected_count": q["projected_count"] if q["projected_count"] is not None else "",
                    "decision": b["reason"] if b["stop"] else f"next {b['next_batch']['count']} seeds",
                }
            )
    return rows
