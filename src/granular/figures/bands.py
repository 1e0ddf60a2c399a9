"""The pooled band samples' distributions (analysis/bands.py): per band height, the CCDFs of
Σ₁₁/E₁ and Σ₃₃/E₃ per region on a log scale against the Exp(1) line, and the shear's two tails
against the Laplace tent, each with its band resampled over packings. Same legibility rules and
helpers as style.py (its module docstring)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from granular.figures import style

TITLES = {
    "11": r"major $\Sigma_{11}/E_{1}$ (continuum's frame)",
    "33": r"minor $\Sigma_{33}/E_{3}$",
    "13": r"shear tails $\pm\Sigma_{13}/b$, $b$ = mean $|\Sigma_{13}|$",
}


def _floor(y):
    """CCDF values for a log axis: zeros (no grain beyond) left out."""
    y = style.values(y)
    return np.where(y > 0, y, np.nan)


def _shade(ax, entry, color):
    t = style.values(entry["t"])
    ax.fill_between(t, _floor(entry["low"]), _floor(entry["high"]), color=color, alpha=0.2, lw=0)


def band_ccdf_figure(result, path):
    """One row per band height, three panels (TITLES); one colour per region, its legend entry
    with n grains, M packings, k of Σ₁₁ and its interval."""
    rows = result["results"]
    if not rows:
        style.notice_figure(f"{result['scene']}: no band grain (no ok packing with grains)", path)
        return
    heights = sorted({r["band_h"] for r in rows})
    fig, axes = plt.subplots(
        len(heights), 3, figsize=(style.WIDTH, 3.4 * len(heights) + 0.8), layout="constrained", squeeze=False
    )
    handles = {}
    for axrow, h in zip(axes, heights, strict=True):
        for i, r in enumerate(x for x in rows if x["band_h"] == h):
            color = f"C{i}"
            k = r["components"]["11"]
            label = (
                f"{r['region']}: n = {r['n']}, M = {r['packings']}, k₁₁ = {style.number(k['shape']):.2f} "
                f"[{style.number(k['shape_ci'][0]):.2f}, {style.number(k['shape_ci'][1]):.2f}]"
            )
            for ax, c in zip(axrow[:2], ("11", "33"), strict=True):
                e = r["components"][c]["ccdf"]
                (line,) = ax.semilogy(style.values(e["t"]), _floor(e["ccdf"]), "-", color=color, lw=1.2)
                _shade(ax, e, color)
                handles.setdefault(label, line)
            shear = r["components"]["13"]
            for key, ls in (("ccdf_positive", "-"), ("ccdf_negative", "--")):
                e = shear[key]
                axrow[2].semilogy(style.values(e["t"]), _floor(e["ccdf"]), ls, color=color, lw=1.2)
                _shade(axrow[2], e, color)
        t = np.linspace(0, 6, 61)
        here = [x for x in rows if x["band_h"] == h]
        count = f"band h = {h:g} m: M = {max(x['packings'] for x in here)}, n = {max(x['n'] for x in here)} grains"
        for ax, c in zip(axrow, ("11", "33", "13"), strict=True):
            law = 0.5 * np.exp(-t) if c == "13" else np.exp(-t)
            ax.semilogy(t, law, "k:", lw=1.2)
            ax.set_title(f"{TITLES[c]}\n{count}")
            ax.set_xlabel("normalised value t (1)" if c != "13" else "t = ±Σ₁₃/b (1)")
            ax.set_ylim(1e-4, 1.5)
            ax.set_xlim(0, 6)
        axrow[0].set_ylabel("P(X > t), over every grain of the band")
        axrow[1].set_ylabel("P(X > t)")
        axrow[2].set_ylabel("P(Σ₁₃/b > t) solid, P(−Σ₁₃/b > t) dashed")
    (law,) = axes[0][0].plot([], [], "k:", label=r"Exp(1): $e^{-t}$; shear: Laplace tent $\frac{1}{2}e^{-t}$")
    style.header(
        fig,
        f"{result['scene']}: pooled band samples (shaded: {int(100 * result['level'])} % band resampled over packings)",
        [law, *[plt.Line2D([], [], color=h.get_color(), label=lab) for lab, h in handles.items()]],
        2,
    )
    style.save(fig, path)
