"""The packing picture: the grains coloured by their stress, the force chains (contact segments, width
∝ |F|), the control points and, in Case 2, the footing with a panel under it."""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import patheffects
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.patches import Circle, Rectangle

from granular.figures import style


def packing_figure(run, area, points, path, title=""):
    """Disks coloured by their cell stress σ_zz = Σ_zz / V^m (Pa), control points marked, and the
    force chains where the run file has contacts (format version 3): every contact's branch segment
    (centre to centre, centre to contact point at a wall or the footing) with a width proportional to
    |F|. A box much wider than the packing is deep (the packing sample's) is shown in a window around
    the control points, so that the disks stay visible at the report's width; the x label says so.
    Case 2 (a footing in the run) adds a panel of the region under the footing."""
    sigma = run.stress[:, 1, 1] / area
    box = run.meta["box"]
    x0, x1 = box["x_min"], box["x_max"]
    top = float(np.max(run.h + run.r)) * 1.02
    depth = top - box["floor_h"]
    window = ""
    if x1 - x0 > 4.5 * depth:
        centre = float(np.mean([px for _, px, _ in points])) if points else 0.5 * (x0 + x1)
        lo = min(max(centre - 2.25 * depth, x0), x1 - 4.5 * depth)
        window = f" (window of the {x1 - x0:g} m wide box around the control points)"
        x0, x1 = lo, lo + 4.5 * depth
    footing = run.meta.get("footing")
    views = [(x0, x1, box["floor_h"], top, window)]
    half = 3 * footing["width"] if footing is not None else None  # under the footing: 6 widths across
    if footing is not None and 2 * half < 0.6 * (x1 - x0):  # (not when that is most of the box)
        xc, bottom = footing["x_center"], footing["bottom_h"]
        views.append((xc - half, xc + half, max(box["floor_h"], bottom - 1.4 * half), top, " (under the footing)"))
    shown = (run.x + run.r >= x0) & (run.x - run.r <= x1)
    lo, hi = np.percentile(sigma[shown], [1, 99])
    height = float(np.clip(0.8 * style.WIDTH * depth / (x1 - x0) + 1.3, 2.6, 6.5))
    if len(views) > 1:
        height += 0.7 * style.WIDTH * (views[1][3] - views[1][2]) / (views[1][1] - views[1][0]) + 0.6
    fig, axes = plt.subplots(
        len(views),
        1,
        figsize=(style.WIDTH, height),
        layout="constrained",
        squeeze=False,
        height_ratios=[depth / (x1 - x0)] + [(v[3] - v[2]) / (v[1] - v[0]) * 0.7 for v in views[1:]],
    )
    chains = force_chain_segments(run)
    lines = []
    for ax, (v0, v1, b0, b1, note) in zip(axes[:, 0], views, strict=True):
        inside = (run.x + run.r >= v0) & (run.x - run.r <= v1) & (run.h + run.r >= b0)
        patches = [Circle((x, h), r) for x, h, r in zip(run.x[inside], run.h[inside], run.r[inside], strict=True)]
        col = PatchCollection(patches, cmap="viridis", linewidths=0, alpha=0.85 if chains else 1.0)
        col.set_array(sigma[inside])
        col.set_clim(max(lo, 0), hi)
        ax.add_collection(col)
        if chains is not None:
            lines.append(ax.add_collection(LineCollection(chains[0], colors="k", alpha=0.8, capstyle="round")))
        floor = run.meta.get("floor")  # a rough floor's fixed disks: boundary, drawn as the footing is
        if floor:
            disks = [Circle((x, h), r) for x, h, r in zip(floor["x"], floor["h"], floor["r"], strict=True)]
            ax.add_collection(PatchCollection(disks, color="0.4", linewidths=0, zorder=3))
        if footing is not None:
            ax.add_patch(
                Rectangle(
                    (footing["x_center"] - footing["width"] / 2, footing["bottom_h"]),
                    footing["width"],
                    footing.get("thickness", 0.01),
                    color="0.4",
                    zorder=3,
                )
            )
        _mark_points(ax, [p for p in points if v0 <= p[1] <= v1])
        ax.set_xlim(v0, v1)
        ax.set_ylim(b0, b1)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]" + note)
        ax.set_ylabel("h [m]\n(height above the floor)")
    label = r"cell stress $\sigma_{zz}$ [Pa]" + "\n(1st–99th percentile)"
    fig.colorbar(col, ax=axes[:, 0].tolist(), label=label, shrink=0.9)
    if chains is not None:
        title += f"\nforce chains: contact branch segments, width ∝ |F| ({CHAIN_WIDTH:g} D at the mean |F|)"
        fig.canvas.draw()  # the panels' final sizes (constrained layout), to turn metres into points
        for ax, collection, (v0, v1, *_) in zip(axes[:, 0], lines, views, strict=True):
            points_per_m = ax.get_window_extent().width / (v1 - v0) * 72 / fig.dpi
            diameter = 2 * float(np.mean(run.r))
            collection.set_linewidths(CHAIN_WIDTH * diameter * points_per_m * chains[1])
    axes[0, 0].set_title(title)
    style.save(fig, path)


CHAIN_WIDTH = 0.12  # force-chain line width at the mean contact force, in mean grain diameters


CHAIN_CAP = 5.0  # widest line: CHAIN_CAP × the mean's (0.6 D)


def force_chain_segments(run):
    """(segments (C, 2, 2), relative widths |F| / mean |F| capped at CHAIN_CAP) of the run's
    contacts, or None for a run file without contacts (version 2): centre to centre, centre to the
    contact point at a boundary."""
    c = run.contacts
    if c is None or not len(c.id):
        return None
    index = {int(b): k for k, b in enumerate(run.id)}
    centres = np.column_stack([run.x, run.h])
    ends = []
    for column in (0, 1):
        k = np.array([index.get(int(b), -1) for b in c.id[:, column]])
        ends.append(np.where((k >= 0)[:, None], centres[np.maximum(k, 0)], c.point))
    magnitude = np.linalg.norm(c.force, axis=1)
    return np.stack(ends, axis=1), np.minimum(magnitude / magnitude.mean(), CHAIN_CAP)


def _mark_points(ax, points):
    halo = [patheffects.withStroke(linewidth=2, foreground="white")]  # readable on dark and bright disks
    for name, px, ph in points:
        ax.plot(px, ph, "r+", ms=12, mew=2, path_effects=halo, zorder=4)
        ax.annotate(
            name, (px, ph), xytext=(5, 5), textcoords="offset points", color="r", fontweight="bold", path_effects=halo
        )
