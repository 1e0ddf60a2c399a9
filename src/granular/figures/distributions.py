"""The PDF figure of a scene: per control point and component, the measured density and its tail
against the predicted (exponential, Laplace) and fitted laws, with the KS tests (figures/style.py has
the legibility rules)."""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import ticker
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from scipy import stats

from granular import analysis
from granular.figures import style
from granular.physics import continuum

PDF_MIN_SAMPLES = 200  # below this a binned PDF is a few dots: only the tail plot is drawn


DKW_LEVEL = 0.95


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
        if np.isfinite(style.number(e["expected"])) and e["expected"] > 0:
            out.append(("predicted", stats.expon(scale=e["expected"]), dict(color="C0", ls="-")))
        if fit:
            out.append(("fitted", stats.expon(scale=fit["fitted"]["scale"]), dict(color="C1", ls="--")))
        g = e.get("gamma")
        if g and np.isfinite(style.number(g.get("shape"))):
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
    return f"KS p: pred. {style.number(fit['predicted'].get('ks_pvalue')):.2g}, fit {style.number(fit['fitted'].get('ks_pvalue')):.2g}"


def _other_load_level(ax, e):
    """Case 2: the continuum value with the strip load at the level the tests do not use."""
    for level, v in (e.get("levels") or {}).items():
        if level != e.get("load_level") and np.isfinite(style.number(v["expected"])):
            ax.axvline(style.number(v["expected"]), color="0.4", lw=0.8, ls=":")


def _tail_panel(ax, x, c, e, name, count):
    """Empirical tail probability (every sample a point) with the DKW band and the model curves."""
    n = len(x)
    shear = c in analysis.SHEAR
    centre = float(e["expected"]) if shear else -np.inf
    xs, ys, (mx, my) = _tail_steps(x, centre)
    floor = 0.4 / n  # below the last step (1/n) and off a decade (its label would sit in the corner)
    eps = np.sqrt(np.log(2 / (1 - DKW_LEVEL)) / (2 * n))
    lo, hi = (min(x[0], 0.0) if not shear else x[0]), x[-1]
    if np.isfinite(style.number(e["expected"])):  # the continuum value is always in view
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
    for _, dist, line_style in _models(c, e):
        ax.plot(grid, np.maximum(_model_tail(dist, grid, centre), floor * 1e-3), lw=1.2, **line_style)
    ax.axvline(e["expected"], color="C0", lw=0.7, alpha=0.7)
    _other_load_level(ax, e)
    ax.set_yscale("log")
    ax.set_ylim(floor, 1.15)
    ax.set_xlim(lo, hi)
    style.log_axis(ax.yaxis)
    ax.xaxis.set_major_locator(ticker.MaxNLocator(5))
    lab = style.LABELS[c]
    ax.set_ylabel(f"$P({lab[1:-1]} < s)$  |  $P({lab[1:-1]} > s)$" if shear else f"$P({lab[1:-1]} > s)$")
    ax.set_xlabel(r"$s$ [J/m]")
    ax.set_title(f"{name}: {lab} {style.WORDS[c]}\n{count}; {_ks_text(e)}", fontsize=8.5)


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
    for _, dist, line_style in _models(c, e):
        with np.errstate(all="ignore"):
            ax.plot(grid, dist.pdf(grid), lw=1.2, **line_style)
    ax.axvline(e["expected"], color="C0", lw=0.7, alpha=0.7)
    _other_load_level(ax, e)
    ax.set_yscale("log")
    ax.set_ylim(0.5 / (n * width.max()), 3 * dens.max())
    ax.set_xlim(edges[0], edges[-1])
    style.log_axis(ax.yaxis)
    ax.xaxis.set_major_locator(ticker.MaxNLocator(5))
    ax.set_ylabel("PDF [m/J]")
    ax.set_xlabel(r"$s$ [J/m]")
    ax.set_title(f"{name}: {style.LABELS[c]} binned PDF\n{count}; {len(edges) - 1} equal bins", fontsize=8.5)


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
        style.notice_figure(
            f"{scene_result['scene']}: {style.count_text(scene_result.get('n_ok', 0))}, too few samples at "
            "every control point for a distribution (it needs M ≥ 2)",
            path,
        )
        return
    heights = [0.3 if kind == "few" else 1.0 for _, kind, _ in rows]
    fig, axes = plt.subplots(
        len(rows),
        3,
        figsize=(style.WIDTH, 2.55 * sum(heights) + 0.9),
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
                f"{name}: {style.count_text(n, sample)}, too few samples for a distribution",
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
                style.message_panel(
                    ax, f"{name}: {style.LABELS[c]}\n{style.count_text(len(x), packing_sample)}: too few samples"
                )
            elif kind == "tail":
                _tail_panel(ax, x, c, res["components"][c], name, style.count_text(len(x), packing_sample))
            else:
                _pdf_panel(ax, x, c, res["components"][c], name, style.count_text(len(x), packing_sample), bins)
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
    style.header(
        fig,
        f"{scene_result['scene']}: extensive stress Σ = σ·V$^c$ at the control points, "
        f"{style.count_text(scene_result.get('n_ok', '?'))} (compression positive)",
        handles,
        3,
    )
    style.save(fig, path)
