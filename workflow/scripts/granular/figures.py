"""The study's figures (matplotlib, Agg backend, PNG). Each function takes already computed results
(analysis dicts, tables, one run) and a path; the plot_*.py scripts only read files and call them.

Legibility rules (tests/test_figures.py checks them on small and large ensembles):

* Sized for the report: Snakemake's report shows a PNG at its pixel size, up to the window's width,
  so a figure is at most WIDTH = 10.5 in wide at DPI = 110 (≈ 1150 px) with 8–10 pt text.
* No two texts overlap: figure-level legends outside the panels, value labels placed around their
  points by `_place_labels` (a label goes where it hits no other label, point or panel edge), log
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
from matplotlib import patheffects, ticker
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Rectangle
from matplotlib.text import Text
from matplotlib.transforms import Bbox
from scipy import stats

from . import analysis, continuum
from .outputs import atomic_path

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
PDF_MIN_SAMPLES = 200  # below this a binned PDF is a few dots: only the tail plot is drawn
DKW_LEVEL = 0.95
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


def _num(v):
    """JSON null (a NaN written by outputs.write_json) → NaN."""
    return float("nan") if v is None else float(v)


def _save(fig, path):
    """Written atomically (outputs.atomic_path); the format is the path's suffix (the temporary's
    name does not end in it)."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=Path(path).suffix.lstrip(".") or "png", dpi=DPI, bbox_inches="tight")
    finally:
        plt.close(fig)


def _count(n, packing_sample=False):
    if packing_sample:
        return f"n = {n} grains of one packing"
    return f"M = {n} packing" + ("" if n == 1 else "s")


def _log_label(v, pos=None):
    if not np.isfinite(v) or v <= 0:
        return ""
    if 1e-3 <= v < 1e5:
        return f"{v:g}"
    k = int(np.floor(np.log10(v) + 1e-9))
    m = v / 10.0**k
    return f"$10^{{{k}}}$" if abs(m - 1) < 1e-6 else f"${m:g}\\times10^{{{k}}}$"


def _log_axis(axis):
    """Readable log axis (call once its limits are final): labels at the decades when it spans two
    decades or more, at 1, 2, 5 × 10^k below that (1, 1.5, 2, 3, 5, 7 below 0.7 decade), plain
    numbers between 0.001 and 10⁵; minor ticks unlabelled."""
    lo, hi = sorted(axis.get_view_interval())
    span = np.log10(hi / lo) if lo > 0 else 3.0
    subs = (1.0,) if span >= 2 else (1.0, 2.0, 5.0) if span >= 0.7 else (1.0, 1.5, 2.0, 3.0, 5.0, 7.0)
    axis.set_major_locator(ticker.LogLocator(base=10, subs=subs, numticks=12))
    axis.set_major_formatter(ticker.FuncFormatter(_log_label))
    axis.set_minor_locator(ticker.LogLocator(base=10, subs=np.arange(2, 10), numticks=12))
    axis.set_minor_formatter(ticker.NullFormatter())


def _freeze(fig):
    """Run the layout once and keep it: labels placed afterwards do not move the panels."""
    fig.set_dpi(DPI)
    fig.canvas.draw()
    fig.set_layout_engine("none")


def _place_labels(fig, ax, items, obstacles=(), fontsize=7.5):
    """Annotate points without overlaps. items: (x, y, text, color, xycoords or None = data). Each
    label tries positions around its point, nearest first (with a leader line when it has to go
    further out), and takes the first one inside the panel that hits no label placed before, no
    point of `items` and no box in `obstacles` (display coordinates); failing that, the least bad.
    Call after _freeze."""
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


def _header(fig, title, handles, ncol):
    """Title and the figure's one legend above the panels (as the legend's title: constrained
    layout stacks an outside legend and a suptitle on top of each other)."""
    fig.legend(handles=handles, loc="outside upper center", ncol=ncol, frameon=False, title=title, title_fontsize=10)


def _message_panel(ax, text):
    """A panel that says why it has no plot, centred, without axes."""
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes)
    ax.set_axis_off()


def notice_figure(text, path):
    """A figure that says why there is nothing to plot (e.g. every run of the scene failed)."""
    fig, ax = plt.subplots(figsize=(6, 1.5))
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True)
    _save(fig, path)


# ---------------------------------------------------------------------------------------------- #
# distributions at the control points
# ---------------------------------------------------------------------------------------------- #
def _tail_steps(x, centre):
    """The empirical tail function as a polyline: P(Σ ≤ s) for s < centre, P(Σ > s) for s ≥ centre
    (centre = −inf: the survival function P(Σ > s) everywhere); and the points (x_i, fraction of
    the sample at least as far out as x_i) that mark every sample."""
    n = len(x)
    left, right = x[x < centre], x[x >= centre]
    k = len(left)
    i = np.arange(1, k + 1)
    xs_l = np.repeat(left, 2)
    ys_l = np.ravel(np.column_stack([(i - 1) / n, i / n]))
    j = np.arange(k + 1, n + 1)
    xs_r = np.repeat(right, 2)
    ys_r = np.ravel(np.column_stack([(n - j + 1) / n, (n - j) / n]))
    c = centre if np.isfinite(centre) else (right[0] if len(right) else 0.0)
    xs = np.concatenate([xs_l, [c, c], xs_r]) if k else np.concatenate([[min(c, 0.0)], xs_r])
    ys = np.concatenate([ys_l, [k / n, (n - k) / n], ys_r]) if k else np.concatenate([[1.0], ys_r])
    marks = (np.concatenate([left, right]), np.concatenate([i / n, (n - j + 1) / n]))
    return xs, ys, marks


def _model_tail(dist, grid, centre):
    return np.where(grid < centre, dist.cdf(grid), dist.sf(grid)) if np.isfinite(centre) else dist.sf(grid)


def _models(c, e):
    """(label, frozen distribution, style) of the predicted, fitted and Gamma curves of a component."""
    fit = e.get("fit")
    out = []
    if c in analysis.NORMAL:
        if np.isfinite(_num(e["expected"])) and e["expected"] > 0:
            out.append(("predicted", stats.expon(scale=e["expected"]), dict(color="C0", ls="-")))
        if fit:
            out.append(("fitted", stats.expon(scale=fit["fitted"]["scale"]), dict(color="C1", ls="--")))
        g = e.get("gamma")
        if g and np.isfinite(_num(g.get("shape"))):
            out.append(("gamma", stats.gamma(g["shape"], scale=g["scale"]), dict(color="C2", ls=":")))
    elif fit:
        out.append(
            ("predicted", stats.laplace(fit["predicted"]["loc"], fit["predicted"]["scale"]), dict(color="C0", ls="-"))
        )
        out.append(("fitted", stats.laplace(fit["fitted"]["loc"], fit["fitted"]["scale"]), dict(color="C1", ls="--")))
    return out


def _ks_text(e):
    fit = e.get("fit")
    if not fit:
        return "too few for a fit"
    return f"KS p: pred. {_num(fit['predicted'].get('ks_pvalue')):.2g}, fit {_num(fit['fitted'].get('ks_pvalue')):.2g}"


def _other_load_level(ax, e):
    """Case 2: the continuum value with the strip load at the level the tests do not use."""
    for level, v in (e.get("levels") or {}).items():
        if level != e.get("load_level") and np.isfinite(_num(v["expected"])):
            ax.axvline(_num(v["expected"]), color="0.4", lw=0.8, ls=":")


def _tail_panel(ax, x, c, e, name, count):
    """Empirical tail probability (every sample a point) with the DKW band and the model curves."""
    n = len(x)
    shear = c in analysis.SHEAR
    centre = float(e["expected"]) if shear else -np.inf
    xs, ys, (mx, my) = _tail_steps(x, centre)
    floor = 0.4 / n  # below the last step (1/n) and off a decade (its label would sit in the corner)
    eps = np.sqrt(np.log(2 / (1 - DKW_LEVEL)) / (2 * n))
    lo, hi = (min(x[0], 0.0) if not shear else x[0]), x[-1]
    if np.isfinite(_num(e["expected"])):  # the continuum value is always in view
        lo, hi = min(lo, e["expected"]), max(hi, e["expected"])
    pad = 0.04 * (hi - lo if hi > lo else abs(hi) + 1e-12)
    lo, hi = (lo - pad if (shear or lo < 0) else lo), hi + pad
    band_x = np.concatenate([[lo] if not shear else [lo, xs[0]], xs, [hi]])
    band_y = np.concatenate([[1.0] if not shear else [0.0, 0.0], ys, [0.0]])
    ax.fill_between(band_x, np.maximum(band_y - eps, floor), np.minimum(band_y + eps, 1.0), color="0.8", lw=0)
    ax.plot(xs, np.maximum(ys, floor * 1e-3), "-", color="k", lw=1.0 if n <= PDF_MIN_SAMPLES else 1.3)
    if n <= PDF_MIN_SAMPLES:
        ax.plot(mx, my, "o", color="k", ms=3.5 if n <= 50 else 2)
    grid = np.linspace(lo, hi, 600)
    if shear:
        grid = np.sort(np.concatenate([grid, [centre]]))
    for _, dist, style in _models(c, e):
        ax.plot(grid, np.maximum(_model_tail(dist, grid, centre), floor * 1e-3), lw=1.2, **style)
    ax.axvline(e["expected"], color="C0", lw=0.7, alpha=0.7)
    _other_load_level(ax, e)
    ax.set_yscale("log")
    ax.set_ylim(floor, 1.15)
    ax.set_xlim(lo, hi)
    _log_axis(ax.yaxis)
    ax.xaxis.set_major_locator(ticker.MaxNLocator(5))
    lab = LABELS[c]
    ax.set_ylabel(f"$P({lab[1:-1]} < s)$  |  $P({lab[1:-1]} > s)$" if shear else f"$P({lab[1:-1]} > s)$")
    ax.set_xlabel(r"$s$ [J/m]")
    ax.set_title(f"{name}: {lab} {WORDS[c]}\n{count}; {_ks_text(e)}", fontsize=8.5)


def _bin_edges(x, bins):
    """Bin edges by a stated rule: a numpy rule name as given, or (an integer cap) the
    Freedman–Diaconis rule ('fd') with at most `bins` equal bins."""
    if isinstance(bins, str):
        return np.histogram_bin_edges(x, bins)
    edges = np.histogram_bin_edges(x, "fd")
    if len(edges) - 1 > int(bins):
        edges = np.linspace(x[0], x[-1], int(bins) + 1)
    return edges


def _pdf_panel(ax, x, c, e, name, count, bins):
    n = len(x)
    edges = _bin_edges(x, bins)
    counts, _ = np.histogram(x, edges)
    width = np.diff(edges)
    dens = counts / (n * width)
    mid = 0.5 * (edges[1:] + edges[:-1])
    ax.plot(mid[counts > 0], dens[counts > 0], "o", color="k", ms=3)
    grid = np.linspace(edges[0], edges[-1], 600)
    for _, dist, style in _models(c, e):
        with np.errstate(all="ignore"):
            ax.plot(grid, dist.pdf(grid), lw=1.2, **style)
    ax.axvline(e["expected"], color="C0", lw=0.7, alpha=0.7)
    _other_load_level(ax, e)
    ax.set_yscale("log")
    ax.set_ylim(0.5 / (n * width.max()), 3 * dens.max())
    ax.set_xlim(edges[0], edges[-1])
    _log_axis(ax.yaxis)
    ax.xaxis.set_major_locator(ticker.MaxNLocator(5))
    ax.set_ylabel("PDF [m/J]")
    ax.set_xlabel(r"$s$ [J/m]")
    ax.set_title(f"{name}: {LABELS[c]} binned PDF\n{count}; {len(edges) - 1} equal bins", fontsize=8.5)


def pdf_figure(point_samples, scene_result, bins, path):
    """Per point: rows of tail probabilities (principal axes, then x–z axes) with the DKW band and
    the predicted, fitted (and Gamma) curves; once a point has PDF_MIN_SAMPLES samples, rows of
    binned PDFs (log y, `bins`: see _bin_edges) as well. point_samples: {point: (n, 2, 2) tensors}."""
    names = [p for p in scene_result["points"] if p in point_samples]
    frames = (("11", "33", "13"), ("xx", "zz", "xz"))
    rows = []
    for name in names:
        n = int(np.all(np.isfinite(point_samples[name]), axis=(-2, -1)).sum())
        if n < 2:  # one short row that says so
            rows.append((name, "few", frames[0]))
            continue
        rows += [(name, "tail", f) for f in frames]
        if n >= PDF_MIN_SAMPLES:
            rows += [(name, "pdf", f) for f in frames]
    if all(kind == "few" for _, kind, _ in rows):  # e.g. a stability scene of one packing
        notice_figure(
            f"{scene_result['scene']}: {_count(scene_result.get('n_ok', 0))}, too few samples at "
            "every control point for a distribution (it needs M ≥ 2)",
            path,
        )
        return
    heights = [0.3 if kind == "few" else 1.0 for _, kind, _ in rows]
    fig, axes = plt.subplots(
        len(rows),
        3,
        figsize=(WIDTH, 2.55 * sum(heights) + 0.9),
        squeeze=False,
        layout="constrained",
        gridspec_kw={"height_ratios": heights},
    )
    comps_of = {}
    for row, (name, kind, frame) in zip(axes, rows, strict=True):
        if kind == "few":
            for ax in row:
                ax.set_axis_off()
            n = int(np.all(np.isfinite(point_samples[name]), axis=(-2, -1)).sum()) if name in point_samples else 0
            sample = scene_result["points"].get(name, {}).get("packing_sample", False)
            row[1].text(
                0.5,
                0.5,
                f"{name}: {_count(n, sample)}, too few samples for a distribution",
                ha="center",
                va="center",
                transform=row[1].transAxes,
            )
            continue
        res = scene_result["points"][name]
        if name not in comps_of:
            comps_of[name] = continuum.components(
                point_samples[name], res.get("frame_theta", res["continuum"]["theta"]["expected"])
            )
        packing_sample = res.get("packing_sample", False)
        for ax, c in zip(row, frame, strict=True):
            x = np.sort(comps_of[name][c][np.isfinite(comps_of[name][c])])
            if len(x) < 2:
                _message_panel(ax, f"{name}: {LABELS[c]}\n{_count(len(x), packing_sample)}: too few samples")
            elif kind == "tail":
                _tail_panel(ax, x, c, res["components"][c], name, _count(len(x), packing_sample))
            else:
                _pdf_panel(ax, x, c, res["components"][c], name, _count(len(x), packing_sample), bins)
    handles = [
        Line2D([], [], color="k", marker="o", ms=3.5, label="measured (every sample; PDF: bins)"),
        Patch(color="0.8", label=f"{DKW_LEVEL:.0%} DKW band of the measured tail"),
        Line2D([], [], color="C0", label="predicted: Exp / Laplace from the continuum"),
        Line2D([], [], color="C1", ls="--", label="fitted (maximum likelihood)"),
        Line2D([], [], color="C2", ls=":", label="Gamma, fitted shape (normal components)"),
        Line2D([], [], color="C0", lw=0.7, alpha=0.7, label="continuum value (load level of the tests)"),
    ]
    if scene_result.get("load_levels"):
        handles.append(Line2D([], [], color="0.4", lw=0.8, ls=":", label="continuum value, load at the other level"))
    _header(
        fig,
        f"{scene_result['scene']}: extensive stress Σ = σ·V$^c$ at the control points, "
        f"{_count(scene_result.get('n_ok', '?'))} (compression positive)",
        handles,
        3,
    )
    _save(fig, path)


# ---------------------------------------------------------------------------------------------- #
# gravity profile, convergence, packing
# ---------------------------------------------------------------------------------------------- #
def profile_figure(scene_result, path):
    prof = scene_result["profile"]
    fig, ax = plt.subplots(figsize=(6, 5.5), layout="constrained")
    if "error" in prof:
        ax.text(0.5, 0.5, prof["error"], ha="center", wrap=True, transform=ax.transAxes)
        ax.set_axis_off()
    else:
        h = np.asarray(prof["profile_h"])
        used = np.asarray(prof["used"])
        # summary.json writes a band without grains as null: float arrays read it back as NaN
        szz = np.asarray(prof["sigma_zz"], dtype=float)
        sxx = np.asarray(prof["sigma_xx"], dtype=float)
        before = " before the load" if "loaded" in prof else ""
        ax.plot(szz[used], h[used], "ko", ms=4, label=r"$\langle\sigma_{zz}\rangle$" + before + " (fitted bands)")
        ax.plot(szz[~used], h[~used], "o", mfc="none", mec="gray", ms=4, label="left out of the fit")
        ax.plot(sxx[used], h[used], "s", color="C2", ms=3, label=r"$\langle\sigma_{xx}\rangle$" + before)
        if "loaded" in prof:  # Case 2 diagnostic: the same bands under the footing's load
            lzz, lxx = (np.asarray(prof["loaded"][c], dtype=float) for c in ("zz", "xx"))
            k = min(len(lzz), len(h))
            ax.plot(lzz[:k], h[:k], ".", color="C3", ms=3, label=r"$\langle\sigma_{zz}\rangle$ loaded (not fitted)")
            ax.plot(lxx[:k], h[:k], ".", color="C1", ms=3, label=r"$\langle\sigma_{xx}\rangle$ loaded (not fitted)")
        hh = np.linspace(0, prof["H"], 50)
        ax.plot(
            prof["gamma"] * (prof["H"] - hh),
            hh,
            "C0-",
            label=f"γ(H−h): H = {prof['H']:.4f} m, γ = {prof['gamma']:.4g} N/m³\n"
            f"n = {prof['porosity']:.3f}, r² = {prof['r2']:.4f}",
        )
        ax.plot(prof["K0"] * prof["gamma"] * (prof["H"] - hh), hh, "C2--", label=f"K₀γ(H−h), K₀ = {prof['K0']:.3f}")
        ax.set_xlabel("band-averaged stress [Pa] (compression positive)")
        ax.set_ylabel("h [m] (height above the floor)")
        top = np.nanmax(np.concatenate([h[np.isfinite(szz)], [prof["H"]]]))
        ax.set_ylim(0, 1.04 * top)
        ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)  # below: hides nothing
    ax.set_title(
        f"{scene_result['scene']}: ensemble-mean stress in horizontal bands\n{_count(scene_result.get('n_ok', '?'))}"
    )
    _save(fig, path)


def convergence_figure(table, scene, path):
    """table: pandas DataFrame of analysis.convergence_rows."""
    comps = ["zz", "xx", "11", "13"]
    points = list(dict.fromkeys(table["point"]))
    m_max = int(table["M"].max()) if len(table) else 0
    if m_max < 3:  # a standard error from M = 2 on: no curve before M = 3
        notice_figure(f"{scene}: {_count(m_max)}, too few for a convergence curve (it needs M ≥ 3)", path)
        return
    fig, axes = plt.subplots(2, 2, figsize=(WIDTH, 7.6), squeeze=False, layout="constrained")
    for ax, c in zip(axes.ravel(), comps, strict=True):
        drawn = False
        for i, p in enumerate(points):
            t = table[(table["point"] == p) & (table["component"] == c)]
            t = t[np.isfinite(t["standard_error"]) & (t["standard_error"] > 0)]
            if len(t) < 2:
                continue
            drawn = True
            cpu = t["cpu_time"].to_numpy()
            ax.plot(cpu, t["standard_error"], "-", color=f"C{i}")
            ax.plot(cpu, t["abs_error"].where(t["abs_error"] > 0), ":", color=f"C{i}", lw=1.0)
            last = t.iloc[-1]
            ax.plot(cpu, last["standard_error"] * np.sqrt(last["M"] / t["M"].to_numpy()), "--", color="gray", lw=0.7)
        if not drawn:
            _message_panel(ax, f"{LABELS[c]}: no point with a standard error at two ensemble sizes")
            continue
        ax.set_xscale("log")
        ax.set_yscale("log")
        _log_axis(ax.xaxis)
        _log_axis(ax.yaxis)
        ax.set_title(f"{LABELS[c]} ({WORDS[c]}), M = 2–{m_max} packings")
        ax.set_xlabel("cumulative CPU time of the ensemble [s]")
        ax.set_ylabel("error of the mean [J/m]")
    handles = [Line2D([], [], color=f"C{i}", lw=2, label=f"point {p}") for i, p in enumerate(points)]
    handles += [
        Line2D([], [], color="k", label="standard error"),
        Line2D([], [], color="k", ls=":", label="|mean − continuum value|"),
        Line2D([], [], color="gray", ls="--", lw=0.7, label="∝ 1/√M"),
    ]
    _header(
        fig,
        f"{scene}: error of the ensemble mean of the extensive stress against the CPU time spent",
        handles,
        min(len(handles), 5),
    )
    _save(fig, path)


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
    height = float(np.clip(0.8 * WIDTH * depth / (x1 - x0) + 1.3, 2.6, 6.5))
    if len(views) > 1:
        height += 0.7 * WIDTH * (views[1][3] - views[1][2]) / (views[1][1] - views[1][0]) + 0.6
    fig, axes = plt.subplots(
        len(views),
        1,
        figsize=(WIDTH, height),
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
    _save(fig, path)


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


# ---------------------------------------------------------------------------------------------- #
# the study
# ---------------------------------------------------------------------------------------------- #
def bp_figure(b_P, path, m=None):
    """b against P over the (scene, point) pairs. m: {scene: M} for the title."""
    pts, reg = b_P["points"], b_P["regression"]
    fig, ax = plt.subplots(figsize=(6.5, 5.2), layout="constrained")
    items = []
    for i, case in enumerate(sorted({p["case"] for p in pts})):
        sel = [p for p in pts if p["case"] == case]
        P = np.array([p["P"] for p in sel])
        b = np.array([p["b"] for p in sel])
        yerr = np.array([[p["b"] - p["b_lo"] for p in sel], [p["b_hi"] - p["b"] for p in sel]])
        ax.errorbar(
            P,
            b,
            xerr=1.96 * np.array([p["P_se"] for p in sel]),
            yerr=yerr,
            fmt="o",
            color=f"C{i}",
            label=f"Case {case}",
        )
        items += [(p["P"], p["b"], f"{p['scene']}:{p['point']}", "0.2", None) for p in sel]
    top_P = (
        max(
            [p["P"] + 1.96 * _num(p["P_se"]) for p in pts if np.isfinite(_num(p["P_se"]))] + [p["P"] for p in pts],
            default=1.0,
        )
        * 1.08
    )
    if np.isfinite(_num(reg.get("slope"))):
        P = np.linspace(0, top_P, 20)
        ax.plot(
            P,
            reg["intercept"] + reg["slope"] * P,
            "k-",
            label=f"b = {reg['intercept']:.2g} + {reg['slope']:.3f} P\nΦ* = {reg['phi_star_deg']:.1f}° "
            f"[{reg['phi_star_ci_deg'][0]:.1f}, {reg['phi_star_ci_deg'][1]:.1f}]",
        )
    ax.set_xlabel("P = ½(Σ₁₁ + Σ₃₃) [J/m] (mean stress level)")
    ax.set_ylabel("b = E|Σ₁₃| [J/m] (Laplace diversity of the shear)")
    ax.set_xlim(0, top_P)
    ax.set_ylim(0, max([p["b_hi"] for p in pts if np.isfinite(_num(p["b_hi"]))], default=1.0) * 1.1)
    counts = ", ".join(f"{v} ({k})" for k, v in (m or {}).items())
    ax.set_title(
        "Shear diversity against the stress level at every control point\n"
        + (f"M = {counts} packings" if counts else "M: see the scenes table")
    )
    leg = ax.legend(fontsize=7.5, loc="upper left")
    _freeze(fig)
    _place_labels(fig, ax, items, [leg.get_window_extent(fig.canvas.get_renderer())], fontsize=7)
    _save(fig, path)


def application_figure(rows, path, source=""):
    n = np.array([r["N"] for r in rows])
    fig, ax = plt.subplots(figsize=(6.5, 5), layout="constrained")
    ax.loglog(n, [r["cv95_erlang"] for r in rows], "k-", label="Erlang closed form")
    ax.loglog(n, [r["inv_sqrt_N"] for r in rows], "k:", label=r"$1/\sqrt{\mathcal{N}}$")
    ax.loglog(n, [r["cv95_gaussian"] for r in rows], "k--", lw=0.8, label=r"$z_{0.95}/\sqrt{\mathcal{N}}$")
    ax.errorbar(
        n,
        [r["cv95_mc"] for r in rows],
        yerr=[1.96 * r["cv95_mc_se"] for r in rows],
        fmt="o",
        color="C0",
        label="Monte Carlo, exponential",
    )
    if "cv95_measured" in rows[0]:
        ax.errorbar(
            n * 1.05,
            [r["cv95_measured"] for r in rows],
            yerr=[1.96 * r["cv95_measured_se"] for r in rows],
            fmt="s",
            color="C3",
            label="Monte Carlo, measured",
        )
    _log_axis(ax.xaxis)
    _log_axis(ax.yaxis)
    ax.set_xlabel(r"grains under the frame $\mathcal{N} = L_f/D$")
    ax.set_ylabel(r"$CV_{95} = (p_{95} - \bar p)/\bar p$ (scatter of the frame pressure)")
    ax.set_title(
        "Buried rigid frame: 95 % scatter of its mean pressure"
        + (f"\nmeasured distribution: {source}" if source else "")
    )
    ax.legend(fontsize=7.5)
    _save(fig, path)


KNOB_WORDS = {
    "safety_factor": "time-step safety factor",
    "unbalanced_force": "unbalanced-force threshold",
    "kinetic_energy": "kinetic-energy threshold",
    "damping": "deposition damping",
}


def _value(v):
    return f"{v:g}".replace("e-0", "e-").replace("e+0", "e")


def knob_figure(rows, quantities, path):
    """Error against cost of the numerical knobs (knob_study.py's rows): one row of panels per knob,
    one column per quantity; |Δ|/SE of each setting against its mean CPU time per run, the settings
    joined in value order and labelled with their value (* = the default); a setting without a
    finished run is a red cross at the top of the panel, at its cost, with its own note. The cost
    axis is the same in every panel."""
    knobs = list(dict.fromkeys(r["knob"] for r in rows))
    m = max(r["n_ok"] + r["n_failed"] for r in rows)
    finite = [_num(r[f"{q}_delta_over_se"]) for r in rows for q in quantities]
    finite = [v for v in finite if np.isfinite(v)]
    any_failed = len(finite) < len(rows) * len(quantities)
    y_top = max(3.0, 1.15 * max(finite, default=0.0)) / (0.8 if any_failed else 1.0)
    xs = [r["cpu_mean"] for r in rows]
    fig, axes = plt.subplots(
        len(knobs), len(quantities), figsize=(WIDTH, 2.45 * len(knobs) + 1.0), squeeze=False, layout="constrained"
    )
    labels = {}
    for i, knob in enumerate(knobs):
        sel = [r for r in rows if r["knob"] == knob]
        colour = ("C0", "C1", "C2", "C4", "C5", "C6", "C8", "C9")[i % 8]  # red (C3) is for failures
        for ax, (q, label) in zip(axes[i], quantities.items(), strict=True):
            x = [r["cpu_mean"] for r in sel]
            y = [_num(r[f"{q}_delta_over_se"]) for r in sel]
            ax.plot(x, y, "o-", color=colour, ms=5, clip_on=False)
            items = []
            for r, xi, yi in zip(sel, x, y, strict=True):
                n = r["n_failed"] + r["n_ok"]
                if np.isfinite(yi):
                    text = _value(r["value"]) + ("*" if r.get("is_default") else "")
                    if r["n_failed"]:
                        text += f" ({r['n_failed']}/{n} failed)"
                    items.append((xi, yi, text, "C3" if r["n_failed"] else colour, None))
                else:
                    ax.plot(xi, 0.9, "X", color="C3", ms=8, transform=ax.get_xaxis_transform(), clip_on=False)
                    note = (
                        f"{_value(r['value'])}: 0/{n} runs finished"
                        if not r["n_ok"]
                        else f"{_value(r['value'])}: no |Δ|/SE ({r['n_ok']}/{n} finished)"
                    )
                    items.append((xi, 0.9, note, "C3", ax.get_xaxis_transform()))
            for level in (1.0, 2.0):
                ax.axhline(level, color="grey", lw=0.8, ls=":" if level == 1 else "--")
            ax.set_xscale("log")
            ax.set_xlim(min(xs) / 1.4, max(xs) * 1.4)
            _log_axis(ax.xaxis)
            ax.set_ylim(0, y_top)
            ax.set_xlabel("mean CPU time per run [s]")
            ax.set_ylabel("|Δ| / SE of Δ")
            ax.set_title(f"{label}\n{KNOB_WORDS.get(knob, knob)}, M = {m} seeds", fontsize=8.5)
            labels[ax] = items
    handles = [
        Line2D([], [], color="grey", ls=":", lw=0.8, label="|Δ| = 1 SE"),
        Line2D([], [], color="grey", ls="--", lw=0.8, label="|Δ| = 2 SE"),
        Line2D([], [], color="C3", marker="X", ls="none", label="no finished run (at its cost)"),
        Line2D([], [], ls="none", label="value* = default; |Δ| = 0: the tightest value"),
    ]
    _header(
        fig, "Numerical knobs, one at a time around the defaults: shift of the ensemble mean against cost", handles, 4
    )
    _freeze(fig)
    for ax, items in labels.items():
        _place_labels(fig, ax, items)
    _save(fig, path)
