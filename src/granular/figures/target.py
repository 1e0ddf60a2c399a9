"""The figure of an adaptive ensemble: the relative standard error of each target
quantity against the packings run and against the CPU-hours spent, with the target, each batch's
decision and the stop."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from granular.figures import style


def target_figure(trail, scene, path):
    """trail: granular.studies.adaptive_trail.scene_trail. Left: relative SE against M; right: against CPU-hours."""
    running = {name: np.asarray(v, float) for name, v in trail["running_relative_se"].items()}
    finite = [v[np.isfinite(v) & (v > 0)] for v in running.values()]
    if not any(len(v) for v in finite):
        style.notice_figure(f"{scene}: no relative standard error yet (it needs two ok packings)", path)
        return
    target = trail["target"]["relative_se"]
    stopped = trail["stopped"]
    m = np.arange(1, len(trail["cumulative_cpu_s"]) + 1)
    hours = np.asarray(trail["cumulative_cpu_s"], float) / 3600.0
    fig, axes = plt.subplots(1, 2, figsize=(style.WIDTH, 4.2), layout="constrained")
    for ax, x, xlabel in (
        (axes[0], m, "packings run M (failed runs included)"),
        (axes[1], hours, "CPU-hours of the simulate jobs"),
    ):
        for i, rel in enumerate(running.values()):
            ax.plot(x, rel, "-", color=f"C{i}", lw=1.2)
            at = [b["n_runs"] - 1 for b in trail["batches"]]
            ax.plot(x[at], rel[at], "o", color=f"C{i}", ms=4)
        ax.axhline(target, color="k", ls="--", lw=1.0)
        ax.axvline(x[stopped["n_runs"] - 1], color="gray", ls=":", lw=1.2)
        log_x = x[-1] > 10 * max(x[0], 1e-12)
        ax.set_xscale("log" if log_x else "linear")
        ax.set_yscale("log")
        if log_x:
            style.log_axis(ax.xaxis)
        style.log_axis(ax.yaxis)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("relative SE of the ensemble mean")
    handles = [Line2D([], [], color=f"C{i}", lw=2, label=name) for i, name in enumerate(running)]
    handles += [
        Line2D([], [], color="k", ls="--", label=f"target {target:g}"),
        Line2D([], [], color="gray", ls="", marker="o", label="decision after a batch"),
        Line2D([], [], color="gray", ls=":", label=f"stop: {stopped['reason']}, M = {stopped['n_runs']}"),
    ]
    style.header(
        fig,
        f"{scene}: relative standard error of the ensemble means against the packings run and the CPU time",
        handles,
        min(len(handles), 4),
    )
    style.save(fig, path)
