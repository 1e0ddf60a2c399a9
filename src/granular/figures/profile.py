"""A scene's gravity profile and convergence figures (figures/style.py has the legibility rules)."""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from granular.figures import style


# ---------------------------------------------------------------------------------------------- #
# gravity profile, convergence, packing
# ---------------------------------------------------------------------------------------------- #
def _pm(prof, key, digits):
    """value ± SE (the jackknife over the packings of gravity_fit.ensemble_profile; the value alone
    where it has none)."""
    se = style.number(prof.get(f"{key}_se"))
    value = f"{prof[key]:.{digits}f}"
    return f"{value} ± {se:.{digits}f}" if np.isfinite(se) else value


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
            label=f"γ(H−h) fitted to the mean profile: H = {_pm(prof, 'H', 4)} m, γ = {_pm(prof, 'gamma', 0)} N/m³\n"
            f"n = {_pm(prof, 'porosity', 4)}, r² = {prof['r2']:.4f} (± SE over the packings, jackknife)",
        )
        ax.plot(prof["K0"] * prof["gamma"] * (prof["H"] - hh), hh, "C2--", label=f"K₀γ(H−h), K₀ = {_pm(prof, 'K0', 3)}")
        ax.set_xlabel("band-averaged stress [Pa] (compression positive)")
        ax.set_ylabel("h [m] (height above the floor)")
        top = np.nanmax(np.concatenate([h[np.isfinite(szz)], [prof["H"]]]))
        ax.set_ylim(0, 1.04 * top)
        ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)  # below: hides nothing
    ax.set_title(
        f"{scene_result['scene']}: ensemble-mean stress in horizontal bands\n{style.count_text(scene_result.get('n_ok', '?'))}"
    )
    style.save(fig, path)


def convergence_figure(table, scene, path):
    """table: pandas DataFrame of analysis.convergence_rows."""
    comps = ["zz", "xx", "11", "13"]
    points = list(dict.fromkeys(table["point"]))
    m_max = int(table["M"].max()) if len(table) else 0
    if m_max < 3:  # a standard error from M = 2 on: no curve before M = 3
        style.notice_figure(
            f"{scene}: {style.count_text(m_max)}, too few for a convergence curve (it needs M ≥ 3)", path
        )
        return
    fig, axes = plt.subplots(2, 2, figsize=(style.WIDTH, 7.6), squeeze=False, layout="constrained")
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
            style.message_panel(ax, f"{style.LABELS[c]}: no point with a standard error at two ensemble sizes")
            continue
        ax.set_xscale("log")
        ax.set_yscale("log")
        style.log_axis(ax.xaxis)
        style.log_axis(ax.yaxis)
        ax.set_title(f"{style.LABELS[c]} ({style.WORDS[c]}), M = 2–{m_max} packings")
        ax.set_xlabel("cumulative CPU time of the ensemble [s]")
        ax.set_ylabel("error of the mean [J/m]")
    handles = [Line2D([], [], color=f"C{i}", lw=2, label=f"point {p}") for i, p in enumerate(points)]
    handles += [
        Line2D([], [], color="k", label="standard error"),
        Line2D([], [], color="k", ls=":", label="|mean − continuum value|"),
        Line2D([], [], color="gray", ls="--", lw=0.7, label="∝ 1/√M"),
    ]
    style.header(
        fig,
        f"{scene}: error of the ensemble mean of the extensive stress against the CPU time spent",
        handles,
        min(len(handles), 5),
    )
    style.save(fig, path)
