"""Case 2's response figures (analysis/response.py makes their inputs): the load fraction by depth,
the band profiles beside the strip-load continuum, and Σ_zz at the points against the lattice angle
under the footing with the contact-force distribution."""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from granular.figures import style
from granular.scene import is_mirror, unmirrored

COMPONENT_LABELS = {"zz": r"$\Delta\sigma_{zz}$", "xx": r"$\Delta\sigma_{xx}$", "xz": r"$\Delta\sigma_{xz}$"}


def _finite(values):
    return np.isfinite(np.asarray(values, float)).any()


def load_by_depth_figure(rows, arr, scene, path):
    """Load fraction against the slab height: each packing (dots), the ensemble mean with its 95 %
    t-interval, the continuum's fraction across the box width."""
    h = np.array([r["slab_h"] for r in rows])
    mean = np.array([r["load_fraction"] for r in rows])
    if not _finite(mean):
        style.notice_figure(f"{scene}: no slab inside the packing with a footing load (Case 2 only)", path)
        return
    fig, ax = plt.subplots(figsize=(6.5, 4.8), layout="constrained")
    per = np.asarray(arr["load_fraction"], float)
    for j, hs in enumerate(h):
        ax.plot(per[:, j], np.full(len(per), hs), "o", color="0.65", ms=3, zorder=1)
    lo = mean - np.array([r["load_fraction_lo"] for r in rows])
    hi = np.array([r["load_fraction_hi"] for r in rows]) - mean
    ax.errorbar(mean, h, xerr=[np.nan_to_num(lo), np.nan_to_num(hi)], fmt="ks", ms=5, capsize=3, zorder=3)
    cont = np.array([r["continuum_fraction"] for r in rows])
    if _finite(cont):
        ax.plot(cont, h, "C0--", marker="D", mfc="none", zorder=2)
    ax.axvline(1.0, color="0.4", lw=0.8, ls=":")
    ax.set_xlabel("load fraction: added vertical force across the slab (stop − pre-load) / the footing's force")
    ax.set_ylabel("slab centre height h [m]")
    span = 0.5 * rows[0]["thickness"]
    ax.set_ylim(max(0.0, h.min() - 2 * span), h.max() + 2 * span)
    M = max(r["M"] for r in rows)
    ax.set_title(f"{scene}: footing's load reached by depth, slabs t = {rows[0]['thickness']:g} m, M = {M}")
    handles = [
        Line2D([], [], color="0.65", marker="o", ls="none", ms=3, label="one packing"),
        Line2D([], [], color="k", marker="s", ls="-", label="ensemble mean, 95 % t-interval over packings"),
        Line2D([], [], color="C0", marker="D", mfc="none", ls="--", label="strip-load continuum across the box width"),
    ]
    ax.legend(handles=handles, fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    style.save(fig, path)


def response_profile_figure(rows, scene, path):
    """Per band (rows) and component (columns): the ensemble mean of the bin means of ΔΣ (stop minus
    pre-load) against |x| with its 95 % t-interval over packings, and the continuum's strip load."""
    rows = [r for r in rows if r["quantity"] == "delta"]
    bands = sorted({r["band_h"] for r in rows}, reverse=True)
    if not rows or not _finite([r["mean_Pa"] for r in rows]):
        style.notice_figure(f"{scene}: no band inside the packing with a footing load (Case 2 only)", path)
        return
    comps = list(COMPONENT_LABELS)
    fig, axes = plt.subplots(
        len(bands), 3, figsize=(style.WIDTH, 2.7 * len(bands) + 0.8), squeeze=False, layout="constrained"
    )
    for i, hb in enumerate(bands):
        for j, comp in enumerate(comps):
            ax = axes[i, j]
            sel = [r for r in rows if r["band_h"] == hb and r["component"] == comp]
            x = np.array([r["x"] for r in sel])
            m = np.array([r["mean_Pa"] for r in sel]) / 1e3
            if not _finite(m):
                style.message_panel(ax, f"band h = {hb:g} m: not inside the packing")
                continue
            lo = m - np.array([r["mean_lo_Pa"] for r in sel]) / 1e3
            hi = np.array([r["mean_hi_Pa"] for r in sel]) / 1e3 - m
            ax.errorbar(x, m, yerr=[np.nan_to_num(lo), np.nan_to_num(hi)], fmt="ko", ms=3, capsize=2, lw=0.8)
            ax.plot(x, np.array([r["continuum_Pa"] for r in sel]) / 1e3, "C3-", lw=1.2)
            ax.axhline(0.0, color="0.6", lw=0.6)
            centre = sel[int(np.argmin(x))]
            if comp == "zz" and np.isfinite(centre.get("ratio", np.nan)):  # the crystal's dip shows here
                ax.text(
                    0.97,
                    0.95,
                    f"centre bin: {centre['ratio']:.2f} [{centre['ratio_lo']:.2f}, {centre['ratio_hi']:.2f}]\n× the strip solution",
                    transform=ax.transAxes,
                    ha="right",
                    va="top",
                    fontsize="small",
                )
            M = max(r["M"] for r in sel)
            ax.set_title(f"{COMPONENT_LABELS[comp]}, band h = {hb:g} m, M = {M}")
            ax.set_xlabel("|x| [m] (x < 0 folded)")
            ax.set_ylabel(f"{COMPONENT_LABELS[comp]} [kPa]")
    handles = [
        Line2D([], [], color="k", marker="o", ms=3, label="ensemble mean of the packings' bin means, 95 % t-interval"),
        Line2D([], [], color="C3", label="strip-load continuum (each packing's F/2a, x₀, H), same bins"),
    ]
    style.header(
        fig,
        f"{scene}: the footing's response across the bands (stop − pre-load, σ_xz sign-flipped on x < 0)",
        handles,
        2,
    )
    style.save(fig, path)


def structure_figure(lattice_angle, point_stress, expected, pdf, fbin_f, scene, path):
    """(a) Σ_zz at the points at the stop against the lattice angle under the footing, one dot per
    packing, with the continuum's expected ensemble mean; (b) the ensemble-mean P(f/⟨f⟩) of the
    region's grain–grain contacts, stop and pre-load, with 95 % t-intervals over packings."""
    angle = np.asarray(lattice_angle, float)
    if not _finite(angle):
        style.notice_figure(f"{scene}: no structure under a footing (Case 2 only)", path)
        return
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(style.WIDTH, 4.6), layout="constrained")
    bases = list(dict.fromkeys(unmirrored(name) for name in point_stress))
    for name, values in point_stress.items():
        mirror = is_mirror(name)
        color = f"C{bases.index(unmirrored(name))}"
        ax.plot(angle, values, "o", mfc="none" if mirror else color, mec=color, ms=5, label=f"{name}")
        mean = style.number(expected.get(name))
        if np.isfinite(mean):
            ls = ":" if mirror else "--"
            ax.axhline(mean, color=color, ls=ls, lw=0.9, label=f"{name}: continuum, expected mean")
    ax.set_xlabel(r"lattice angle arg$\langle\psi_6\rangle$/6 under the footing at the stop [°]")
    ax.set_ylabel(r"$\Sigma_{zz}$ at the point at the stop [J/m]")
    ax.set_title(f"Σ_zz against the lattice angle, M = {int(np.isfinite(angle).sum())} packings")
    ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    for state, color in (("stop", "C3"), ("preload", "C0")):
        d = pdf[state]
        good = np.isfinite(d["mean"]) & (d["mean"] > 0)
        if not good.any():
            continue
        bx.plot(fbin_f[good], d["mean"][good], "o-", color=color, ms=3, label=f"{state} (M = {d['M']})")
        lo = np.where(np.isfinite(d["lo"]) & (d["lo"] > 0), d["lo"], np.nan)
        bx.fill_between(fbin_f[good], lo[good], d["hi"][good], color=color, alpha=0.2, lw=0)
    bx.set_yscale("log")
    style.log_axis(bx.yaxis)
    bx.set_xlim(0, fbin_f[-1] + 0.125)
    bx.set_xlabel(r"$f/\langle f\rangle$: normal force over its mean, grain–grain contacts under the footing")
    bx.set_ylabel(r"P($f/\langle f\rangle$) (density)")
    M = max(pdf["stop"]["M"], pdf["preload"]["M"])
    bx.set_title(f"normal-force distribution under the footing, M = {M}")
    bx.legend(fontsize=7.5, loc="upper right")
    fig.suptitle(f"{scene}: the structure under the footing")
    style.save(fig, path)
