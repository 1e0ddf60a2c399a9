"""The figures' shared style (matplotlib, Agg backend, PNG): sizes, labels, atomic saving, label
placement and the notice figure. Each figure function (figures/*.py) takes already computed results
(analysis dicts, tables, one run) and a path; the plot_*.py scripts only read files and call them.

Legibility rules (tests/test_figures.py checks them on small and large ensembles):

* Sized for the report: Snakemake's report shows a PNG at its pixel size, up to the window's width,
  so a figure is at most WIDTH = 10.5 in wide at DPI = 110 (≈ 1150 px) with 8–10 pt text.
* No two texts overlap: figure-level legends outside the panels, value labels placed around their
  points by `place_labels` (a label goes where it hits no other label, point or panel edge), log
  axes labelled at the decades only (1, 2, 5 × 10^k when the axis spans less than two decades),
  minor ticks unlabelled.
* An axis of a quantity that cannot be negative (probability, density, error, |Δ|/SE, height)
  starts at 0 or is logarithmic; a setting with no value is a marked point with its own note.
* Every panel has axis labels with units and says how many samples (M packings, n grains) it shows.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib import ticker
from matplotlib.text import Text
from matplotlib.transforms import Bbox

from granular.io.outputs import atomic_path

LABELS = {
    "xx": r"$\Sigma_{xx}$",
    "zz": r"$\Sigma_{zz}$",
    "xz": r"$\Sigma_{xz}$",
    "11": r"$\Sigma_{11}$",
    "33": r"$\Sigma_{33}$",
    "13": r"$\Sigma_{13}$",
}
WORDS = {
    "xx": "horizontal",
    "zz": "vertical",
    "xz": "shear in x–z axes",
    "11": "major principal",
    "33": "minor principal",
    "13": "shear in principal axes",
}
DPI = 110
WIDTH = 10.5  # in: 1155 px at DPI
GAP = 2.0  # px: labels closer than this read as one
matplotlib.rcParams.update(
    {
        "font.size": 9,
        "axes.titlesize": 9,
        "axes.labelsize": 9,
        "xtick.labelsize": 8,
        "ytick.labelsize": 8,
        "legend.fontsize": 8,
        "figure.titlesize": 10,
    }
)


def number(v):
    """JSON null (a NaN written by outputs.write_json) → NaN."""
    return float("nan") if v is None else float(v)


def values(v):
    """A JSON list with nulls (NaNs written by outputs.write_json) as a float array."""
    return np.array([np.nan if x is None else x for x in v], float)


def save(fig, path):
    """Written atomically (outputs.atomic_path); the format is the path's suffix (the temporary's
    name does not end in it)."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=Path(path).suffix.lstrip(".") or "png", dpi=DPI, bbox_inches="tight")
    finally:
        plt.close(fig)


def count_text(n, packing_sample=False):
    if packing_sample:
        return f"n = {n} grains of one packing"
    return f"M = {n} packing" + ("" if n == 1 else "s")


def log_label(v, pos=None):
    if not np.isfinite(v) or v <= 0:
        return ""
    if 1e-3 <= v < 1e5:
        return f"{v:g}"
    k = int(np.floor(np.log10(v) + 1e-9))
    m = v / 10.0**k
    return f"$10^{{{k}}}$" if abs(m - 1) < 1e-6 else f"${m:g}\\times10^{{{k}}}$"


def log_axis(axis):
    """Readable log axis (call once its limits are final): labels at the decades when it spans two
    decades or more, at 1, 2, 5 × 10^k below that (1, 1.5, 2, 3, 5, 7 below 0.7 decade), plain
    numbers between 0.001 and 10⁵; minor ticks unlabelled."""
    lo, hi = sorted(axis.get_view_interval())
    span = np.log10(hi / lo) if lo > 0 else 3.0
    subs = (1.0,) if span >= 2 else (1.0, 2.0, 5.0) if span >= 0.7 else (1.0, 1.5, 2.0, 3.0, 5.0, 7.0)
    axis.set_major_locator(ticker.LogLocator(base=10, subs=subs, numticks=12))
    axis.set_major_formatter(ticker.FuncFormatter(log_label))
    axis.set_minor_locator(ticker.LogLocator(base=10, subs=np.arange(2, 10), numticks=12))
    axis.set_minor_formatter(ticker.NullFormatter())


def freeze(fig):
    """Run the layout once and keep it: labels placed afterwards do not move the panels."""
    fig.set_dpi(DPI)
    fig.canvas.draw()
    fig.set_layout_engine("none")


def place_labels(fig, ax, items, obstacles=(), fontsize=7.5):
    """Annotate points without overlaps. items: (x, y, text, color, xycoords or None = data). Each
    label tries positions around its point, nearest first (with a leader line when it has to go
    further out), and takes the first one inside the panel that hits no label placed before, no
    point of `items` and no box in `obstacles` (display coordinates); failing that, the least bad.
    Call after freeze."""
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    pts = []
    for x, y, _, _, coords in items:
        px, py = (coords or ax.transData).transform((x, y))
        pts.append(Bbox.from_extents(px - 4, py - 4, px + 4, py + 4))
    taken = list(obstacles)

    def cost(box, own):
        out = 0.0 if (frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1) else 1e6
        for other in taken + [p for k, p in enumerate(pts) if k != own]:
            w = min(box.x1, other.x1) - max(box.x0, other.x0) + 2 * GAP
            h = min(box.y1, other.y1) - max(box.y0, other.y0) + 2 * GAP
            if w > 0 and h > 0:
                out += w * h
        return out

    placed = []
    for k, (x, y, text, color, coords) in enumerate(items):
        best = None
        for r in (5, 11, 18, 28, 40, 55, 75):
            for dx, dy, ha, va in (
                (r, 0.5 * r, "left", "bottom"),
                (r, -0.5 * r, "left", "top"),
                (-r, 0.5 * r, "right", "bottom"),
                (-r, -0.5 * r, "right", "top"),
                (0, r, "center", "bottom"),
                (0, -r, "center", "top"),
                (r, 0, "left", "center"),
                (-r, 0, "right", "center"),
                (0.5 * r, r, "left", "bottom"),
                (-0.5 * r, r, "right", "bottom"),
                (0.5 * r, -r, "left", "top"),
                (-0.5 * r, -r, "right", "top"),
            ):
                arrow = dict(arrowstyle="-", lw=0.5, color="0.5", shrinkA=0, shrinkB=3) if r > 15 else None
                a = ax.annotate(
                    text,
                    (x, y),
                    xycoords=coords or "data",
                    xytext=(dx, dy),
                    textcoords="offset points",
                    ha=ha,
                    va=va,
                    fontsize=fontsize,
                    color=color,
                    arrowprops=arrow,
                    annotation_clip=False,
                )
                a.set_in_layout(False)
                a.update_positions(renderer)
                box = Text.get_window_extent(a, renderer)  # the text, without its leader line
                c = cost(box, k)
                if best is None or c < best[0]:
                    if best is not None:
                        best[1].remove()
                    best = (c, a, box)
                else:
                    a.remove()
                if c == 0:
                    break
            if best[0] == 0:
                break
        taken.append(best[2])
        placed.append(best[1])
    return placed


def header(fig, title, handles, ncol):
    """Title and the figure's one legend above the panels (as the legend's title: constrained
    layout stacks an outside legend and a suptitle on top of each other)."""
    fig.legend(handles=handles, loc="outside upper center", ncol=ncol, frameon=False, title=title, title_fontsize=10)


def message_panel(ax, text):
    """A panel that says why it has no plot, centred, without axes."""
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes)
    ax.set_axis_off()


def notice_figure(text, path):
    """A figure that says why there is nothing to plot (e.g. every run of the scene failed)."""
    fig, ax = plt.subplots(figsize=(6, 1.5))
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True)
    save(fig, path)
