"""The study's figures (matplotlib, Agg backend, PNG). Each function takes already computed results
(analysis dicts, tables, one run) and a path; the plot_*.py scripts only read files and call them."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
from scipy import stats  # noqa: E402

from . import analysis, continuum  # noqa: E402

LABELS = {"xx": r"$\Sigma_{xx}$", "zz": r"$\Sigma_{zz}$", "xz": r"$\Sigma_{xz}$",
          "11": r"$\Sigma_{11}$", "33": r"$\Sigma_{33}$", "13": r"$\Sigma_{13}$"}


def _num(v):
    """JSON null (a NaN written by smk.write_json) → NaN."""
    return float("nan") if v is None else float(v)


def _save(fig, path):
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def notice_figure(text, path):
    """A figure that says why there is nothing to plot (e.g. every run of the scene failed)."""
    fig, ax = plt.subplots(figsize=(6, 1.5))
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True)
    _save(fig, path)


def pdf_figure(point_samples, scene_result, bins, path):
    """Grid (points × components) of empirical PDFs (log y) with the predicted and fitted curves.
    point_samples: {point: (n, 2, 2) tensors}."""
    names = [p for p in scene_result["points"] if p in point_samples]
    fig, axes = plt.subplots(len(names), 6, figsize=(18, 2.8 * len(names)), squeeze=False)
    for row, name in zip(axes, names):
        res = scene_result["points"][name]
        comps = continuum.components(point_samples[name], res.get("frame_theta", res["continuum"]["theta"]["expected"]))
        for ax, c in zip(row, analysis.ALL_COMPONENTS):
            x = comps[c][np.isfinite(comps[c])]
            e = res["components"][c]
            if len(x) < 2:
                ax.text(0.5, 0.5, "no samples", ha="center", transform=ax.transAxes)
                continue
            dens, edges = np.histogram(x, bins=bins, density=True)
            mid = 0.5 * (edges[1:] + edges[:-1])
            ax.semilogy(mid[dens > 0], dens[dens > 0], "o", ms=3, color="k", label=f"measured (n={len(x)})")
            grid = np.linspace(edges[0], edges[-1], 300)
            fit = e.get("fit")
            if fit and c in analysis.NORMAL:
                pos = grid[grid > 0]
                if e["expected"] > 0:
                    ax.semilogy(pos, stats.expon.pdf(pos, scale=e["expected"]), "C0-", label="predicted Exp")
                ax.semilogy(pos, stats.expon.pdf(pos, scale=fit["fitted"]["scale"]), "C1--", label="fitted Exp")
                g = e.get("gamma")
                if g:
                    ax.semilogy(pos, stats.gamma.pdf(pos, g["shape"], scale=g["scale"]), "C2:",
                                label=f"Gamma k={g['shape']:.2f}")
                p = fit["predicted"].get("ks_pvalue", np.nan)
            elif fit:
                ax.semilogy(grid, stats.laplace.pdf(grid, fit["predicted"]["loc"], fit["predicted"]["scale"]), "C0-",
                            label="predicted Laplace")
                ax.semilogy(grid, stats.laplace.pdf(grid, fit["fitted"]["loc"], fit["fitted"]["scale"]), "C1--",
                            label="fitted Laplace")
                p = fit["predicted"].get("ks_pvalue", np.nan)
            else:
                p = np.nan
            ax.axvline(e["expected"], color="C0", lw=0.8)
            for lvl, v in e.get("levels", {}).items():       # Case 2: the other load level, for comparison
                if lvl != e.get("load_level"):
                    ax.axvline(_num(v["expected"]), color="gray", lw=0.8, ls=":", label=f"expected, load at {lvl}")
            ax.set_title(f"{name} {LABELS[c]}  KS p={_num(p):.2g}", fontsize=9)
            ax.set_xlabel("J/m", fontsize=8)
            ax.set_ylim(bottom=max(dens[dens > 0].min() / 3, 1e-12))
            ax.tick_params(labelsize=7)
        row[0].legend(fontsize=6)
        row[2].legend(fontsize=6)
    fig.suptitle(f"{scene_result['scene']}: PDFs of the extensive stress (x–h axes, h up, and the fixed principal frame "
                 f"of the expected ensemble mean)")
    fig.tight_layout()
    _save(fig, path)


def profile_figure(scene_result, path):
    prof = scene_result["profile"]
    fig, ax = plt.subplots(figsize=(5, 5))
    if "error" in prof:
        ax.text(0.5, 0.5, prof["error"], ha="center", wrap=True, transform=ax.transAxes)
    else:
        h = np.asarray(prof["profile_h"])
        used = np.asarray(prof["used"])
        # summary.json writes a band without grains as null: float arrays read it back as NaN
        szz = np.asarray(prof["sigma_zz"], dtype=float)
        sxx = np.asarray(prof["sigma_xx"], dtype=float)
        before = " before the load" if "loaded" in prof else ""
        ax.plot(szz[used], h[used], "ko", ms=4, label=r"$\langle\sigma_{zz}\rangle$" + before + " (fitted bands)")
        ax.plot(szz[~used], h[~used], "o", mfc="none", mec="gray", ms=4, label="left out")
        ax.plot(sxx[used], h[used], "s", color="C2", ms=3, label=r"$\langle\sigma_{xx}\rangle$" + before)
        if "loaded" in prof:         # Case 2 diagnostic: the same bands under the footing's load
            lzz, lxx = (np.asarray(prof["loaded"][c], dtype=float) for c in ("zz", "xx"))
            k = min(len(lzz), len(h))
            ax.plot(lzz[:k], h[:k], ".", color="C3", ms=3, label=r"$\langle\sigma_{zz}\rangle$ loaded (not fitted)")
            ax.plot(lxx[:k], h[:k], ".", color="C1", ms=3, label=r"$\langle\sigma_{xx}\rangle$ loaded (not fitted)")
        hh = np.linspace(0, prof["H"], 50)
        ax.plot(prof["gamma"] * (prof["H"] - hh), hh, "C0-",
                label=f"γ(H−h): H={prof['H']:.4f} m, γ={prof['gamma']:.4g} N/m³\n"
                      f"n={prof['porosity']:.3f}, r²={prof['r2']:.4f}")
        ax.plot(prof["K0"] * prof["gamma"] * (prof["H"] - hh), hh, "C2--", label=f"K₀γ(H−h), K₀={prof['K0']:.3f}")
        ax.set_xlabel("stress [Pa]")
        ax.set_ylabel("h [m]")
        ax.legend(fontsize=7)
    ax.set_title(f"{scene_result['scene']}: ensemble-mean band stress")
    _save(fig, path)


def convergence_figure(table, scene, path):
    """table: pandas DataFrame of analysis.convergence_rows."""
    comps = ["zz", "xx", "11", "13"]
    points = list(dict.fromkeys(table["point"]))
    fig, axes = plt.subplots(1, len(comps), figsize=(4.2 * len(comps), 3.6), squeeze=False)
    for ax, c in zip(axes[0], comps):
        for i, p in enumerate(points):
            t = table[(table["point"] == p) & (table["component"] == c)]
            if len(t) < 2:
                continue
            ax.loglog(t["cpu_time"], t["standard_error"], "-", color=f"C{i}", label=f"{p} se")
            ax.loglog(t["cpu_time"], t["abs_error"].clip(lower=1e-12), ":", color=f"C{i}", lw=0.8,
                      label=f"{p} |mean−exp.|")
            last = t.iloc[-1]
            m = t["M"].to_numpy()
            ax.loglog(t["cpu_time"], last["standard_error"] * np.sqrt(last["M"] / m), "--", color="gray", lw=0.7)
        ax.set_title(f"{scene} {LABELS[c]} (dashed: ∝ 1/√M)", fontsize=9)
        ax.set_xlabel("cumulative CPU time [s]")
        ax.set_ylabel("J/m")
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    _save(fig, path)


def packing_figure(run, area, points, path, title=""):
    """Disks coloured by their cell stress σ_zz = Σ_zz / V^m (Pa), control points marked."""
    sigma = run.stress[:, 1, 1] / area
    fig, ax = plt.subplots(figsize=(10, 5))
    patches = [Circle((x, h), r) for x, h, r in zip(run.x, run.h, run.r)]
    lo, hi = np.percentile(sigma, [1, 99])
    col = PatchCollection(patches, cmap="viridis", linewidths=0)
    col.set_array(sigma)
    col.set_clim(max(lo, 0), hi)
    ax.add_collection(col)
    fig.colorbar(col, ax=ax, label=r"cell stress $\sigma_{zz}$ [Pa]")
    for name, px, ph in points:
        ax.plot(px, ph, "r+", ms=12, mew=2)
        ax.annotate(name, (px, ph), xytext=(4, 4), textcoords="offset points", color="r")
    box = run.meta["box"]
    ax.set_xlim(box["x_min"], box["x_max"])
    ax.set_ylim(box["floor_h"], float(np.max(run.h + run.r)) * 1.02)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("h [m]")
    ax.set_title(title)
    _save(fig, path)


def bp_figure(b_P, path):
    pts, reg = b_P["points"], b_P["regression"]
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    for i, case in enumerate(sorted({p["case"] for p in pts})):
        sel = [p for p in pts if p["case"] == case]
        P = np.array([p["P"] for p in sel])
        b = np.array([p["b"] for p in sel])
        yerr = np.array([[p["b"] - p["b_lo"] for p in sel], [p["b_hi"] - p["b"] for p in sel]])
        ax.errorbar(P, b, xerr=1.96 * np.array([p["P_se"] for p in sel]), yerr=yerr, fmt="o", color=f"C{i}",
                    label=f"Case {case}")
        for p in sel:
            ax.annotate(f"{p['scene']}:{p['point']}", (p["P"], p["b"]), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
    if np.isfinite(_num(reg.get("slope"))):
        P = np.linspace(0, max(p["P"] for p in pts) * 1.1, 20)
        ax.plot(P, reg["intercept"] + reg["slope"] * P, "k-",
                label=f"b = {reg['intercept']:.2g} + {reg['slope']:.3f} P\nΦ* = {reg['phi_star_deg']:.1f}° "
                      f"[{reg['phi_star_ci_deg'][0]:.1f}, {reg['phi_star_ci_deg'][1]:.1f}]")
    ax.set_xlabel("P = ½(Σ₁₁ + Σ₃₃) [J/m]")
    ax.set_ylabel("b = E|Σ₁₃| [J/m]")
    ax.legend(fontsize=7)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    _save(fig, path)


def application_figure(rows, path, source=""):
    n = np.array([r["N"] for r in rows])
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.loglog(n, [r["cv95_erlang"] for r in rows], "k-", label="Erlang closed form")
    ax.loglog(n, [r["inv_sqrt_N"] for r in rows], "k:", label=r"$1/\sqrt{\mathcal{N}}$")
    ax.loglog(n, [r["cv95_gaussian"] for r in rows], "k--", lw=0.8, label=r"$z_{0.95}/\sqrt{\mathcal{N}}$")
    ax.errorbar(n, [r["cv95_mc"] for r in rows], yerr=[1.96 * r["cv95_mc_se"] for r in rows], fmt="o", color="C0",
                label="Monte Carlo, exponential")
    if "cv95_measured" in rows[0]:
        ax.errorbar(n * 1.05, [r["cv95_measured"] for r in rows], yerr=[1.96 * r["cv95_measured_se"] for r in rows],
                    fmt="s", color="C3", label=f"Monte Carlo, measured {source}")
    ax.set_xlabel(r"grains under the frame $\mathcal{N} = L_f/D$")
    ax.set_ylabel(r"$CV_{95} = (p_{95} - \bar p)/\bar p$")
    ax.legend(fontsize=7)
    _save(fig, path)
