"""Figures of the independence tests: the correlation of the cell stress against distance
along the bands, and the buried frame measured as sliding windows. Same legibility rules and
helpers as style.py (its module docstring)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from granular.figures import style
from granular.stats.grain_bands import COMPONENTS
from granular.studies.measured_frame import min_disjoint_windows

WORDS = {
    "zz": r"vertical $\sigma_{zz}/\sigma^c_{zz}$",
    "xx": r"horizontal $\sigma_{xx}/\sigma^c_{xx}$",
    "xz": r"shear $(\sigma_{xz}-\sigma^c_{xz})/P^c$",
}


def _bands(scenes):
    """(label, scene result, band) of every band that has grains, in scene order."""
    out = []
    for scene, res in scenes.items():
        for band in res["bands"]:
            corr = band["correlation"]
            if corr["n_grains"] == 0:
                continue
            what = "packing sample" if band["packing_sample"] else f"M = {corr['n_packings']}"
            out.append((f"{scene}, h = {band['h']:g} m ({what}, n = {corr['n_grains']} grains)", res, band))
    return out


def correlation_figure(scenes, path):
    """ρ(r) of the three normalised components against r/D, one line per scene band, with its
    bootstrap interval shaded (none when the band has too few resampling units)."""
    bands = _bands(scenes)
    if not bands:
        style.notice_figure("no scene has grains in a band (gather.grains: false, or no ok run)", path)
        return
    fig, axes = plt.subplots(1, len(COMPONENTS), figsize=(style.WIDTH, 4.2), layout="constrained", sharey=True)
    handles = []
    for ax, c in zip(axes, COMPONENTS, strict=True):
        for i, (label, _, band) in enumerate(bands):
            corr = band["correlation"]
            e = corr["components"][c]
            r = style.values(corr["r_D"])
            (line,) = ax.plot(r, style.values(e["rho_r"]), "-o", ms=2.5, lw=1.0, color=f"C{i}", label=label)
            ax.fill_between(
                r, style.values(e["rho_r_ci"][0]), style.values(e["rho_r_ci"][1]), color=f"C{i}", alpha=0.2, lw=0
            )
            if c == COMPONENTS[0]:
                handles.append(line)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlim(0, max(float(style.values(b[2]["correlation"]["r_D"]).max()) for b in bands) + 0.5)
        ax.set_xlabel("horizontal distance r / D")
        ax.set_ylabel("correlation ρ(r) between cells of one packing" if c == COMPONENTS[0] else "ρ(r)")
        ax.yaxis.set_tick_params(labelleft=True)
        ax.set_title(f"{WORDS[c]}\nn = {sum(b[2]['correlation']['n_grains'] for b in bands)} grains in all")
    fig.legend(handles=handles, loc="outside lower center", ncol=1, fontsize=7.5)
    fig.suptitle(
        "Spatial correlation of the cell stress along the band at each control height "
        "(normalised by the local continuum; 95 % bootstrap band)"
    )
    style.save(fig, path)


def _positive(v):
    v = style.values(v)
    return np.where(v > 0, v, np.nan)


def frame_figure(scenes, path, n_mark=100):
    """CV₉₅ of the frame against 𝒩 (log–log) for every Case 1 band: the Erlang law, independent draws
    from the band's own marginal, the sliding windows measured (95 % bootstrap interval) and the
    N_eff prediction (its 95 % band), with the values at 𝒩 = n_mark written out."""
    bands = [b for b in _bands(scenes) if b[1]["case"] == 1]
    if not bands:
        style.notice_figure("no Case 1 scene has grains in a band: no measured frame", path)
        return
    fig, ax = plt.subplots(figsize=(7.8, 5.6), layout="constrained")
    n = np.array([r["N"] for r in bands[0][2]["frame"]], float)
    ax.plot(
        n,
        _positive([r["cv95_erlang"] for r in bands[0][2]["frame"]]),
        "k-",
        lw=1.5,
        label="Erlang (independent exponentials)",
    )
    notes = []
    for i, (label, _, band) in enumerate(bands):
        rows = band["frame"]
        n = np.array([r["N"] for r in rows], float)
        col, short = f"C{i}", band_name(label)
        ax.plot(
            n,
            _positive([r["cv95_independent"] for r in rows]),
            "--",
            color=col,
            lw=1.0,
            label=f"{short}: independent draws from its marginal",
        )
        pred = _positive([r["cv95_predicted"] for r in rows])
        lo, hi = (_positive([r["cv95_predicted_ci"][j] for r in rows]) for j in (0, 1))
        ax.plot(n, pred, ":", color=col, lw=1.5, label=f"{short}: predicted from " + r"$N_{eff}$ (lag correlations)")
        ax.fill_between(n, lo, hi, color=col, alpha=0.15, lw=0)
        meas = _positive([r["cv95_windows"] for r in rows])
        err = np.array(
            [
                meas - _positive([r["cv95_windows_ci"][0] for r in rows]),
                _positive([r["cv95_windows_ci"][1] for r in rows]) - meas,
            ]
        )
        enough = np.array([bool(r["enough_windows"]) for r in rows])
        shift = n * (1 + 0.04 * (i + 1))
        ax.errorbar(
            shift[enough],
            meas[enough],
            yerr=np.where(np.isfinite(err), err, 0.0)[:, enough],
            fmt="o",
            ms=4,
            color=col,
            capsize=2,
            label=f"{short}: sliding windows measured ({label.split(' (')[1][:-1]})",
        )
        if (~enough & np.isfinite(meas)).any():
            ax.plot(
                shift[~enough],
                meas[~enough],
                "o",
                ms=4,
                mfc="none",
                color=col,
                label=f"{short}: windows, fewer than {min_disjoint_windows(0.95)} disjoint (biased low)",
            )
        at = [r for r in rows if r["N"] == n_mark]
        if at:
            r = at[0]
            few = "" if r["enough_windows"] else f" (from {r['n_disjoint_windows']} disjoint windows)"
            notes.append(
                f"{short}: measured {_fmt(r['cv95_windows'])}{few}, predicted {_fmt(r['cv95_predicted'])} "
                f"[{_fmt(r['cv95_predicted_ci'][0])}, {_fmt(r['cv95_predicted_ci'][1])}], "
                f"independent {_fmt(r['cv95_independent'])}"
            )
    ax.set_xscale("log")
    ax.set_yscale("log")
    style.log_axis(ax.xaxis)
    style.log_axis(ax.yaxis)
    ax.set_xlabel(r"grains under the frame $\mathcal{N} = L_f/D$ (adjacent grains of the band)")
    ax.set_ylabel(r"$CV_{95} = (p_{95} - \bar p)/\bar p$ of the frame pressure")
    erlang = [r["cv95_erlang"] for r in bands[0][2]["frame"] if r["N"] == n_mark]
    head = rf"at $\mathcal{{N}}$ = {n_mark}: Erlang {_fmt(erlang[0])}" if erlang else ""
    ax.set_title(
        r"Buried frame as it really is: window means of $\mathcal{N}$ adjacent grains of "
        r"$\Sigma_{zz}/(\gamma(H-h)V^c)$" + "\n"
        f"n = {sum(b[2]['correlation']['n_grains'] for b in bands)} grains; {head}\n"
        + "\n".join(notes)
        + "\n(a filled point without a bar: fewer resampling units than min_units)",
        fontsize=8,
    )
    fig.legend(loc="outside lower center", ncol=2, fontsize=7)
    style.save(fig, path)


def band_name(label):
    return label.split(" (")[0]


def _fmt(v):
    return "n/a" if v is None or not np.isfinite(v) else f"{v:.3f}"
