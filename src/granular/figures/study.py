"""The study's figures across scenes: b–P with Φ*, the buried frame's CV₉₅ against 𝒩, and the knob
study's error against cost (figures/style.py has the legibility rules)."""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from granular.figures import style


# ---------------------------------------------------------------------------------------------- #
# the study
# ---------------------------------------------------------------------------------------------- #
def _P_interval(p):
    """The stress level's interval: the analysis' Student-t interval over the n packings (t₀.₉₇₅,₇ =
    2.36 at M = 8, not 1.96)."""
    return style.number(p["P_lo"]), style.number(p["P_hi"])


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
            xerr=np.array([[p["P"] - _P_interval(p)[0] for p in sel], [_P_interval(p)[1] - p["P"] for p in sel]]),
            yerr=yerr,
            fmt="o",
            color=f"C{i}",
            label=f"Case {case}",
        )
        items += [(p["P"], p["b"], f"{p['scene']}:{p['point']}", "0.2", None) for p in sel]
    top_P = (
        max(
            [_P_interval(p)[1] for p in pts if np.isfinite(_P_interval(p)[1])] + [p["P"] for p in pts],
            default=1.0,
        )
        * 1.08
    )
    if np.isfinite(style.number(reg.get("slope"))):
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
    ax.set_ylim(0, max([p["b_hi"] for p in pts if np.isfinite(style.number(p["b_hi"]))], default=1.0) * 1.1)
    counts = ", ".join(f"{v} ({k})" for k, v in (m or {}).items())
    ax.set_title(
        "Shear diversity against the stress level at every control point\n"
        + (f"M = {counts} packings" if counts else "M: see the scenes table")
    )
    leg = ax.legend(fontsize=7.5, loc="upper left")
    style.freeze(fig)
    style.place_labels(fig, ax, items, [leg.get_window_extent(fig.canvas.get_renderer())], fontsize=7)
    style.save(fig, path)


def _bars(rows, tag):
    """Error bars from the rows' own 95 % intervals (cv95_<tag>_ci: ± z·SE of a Monte Carlo of 10 000
    frames, where the normal quantile is the right one)."""
    return np.array(
        [
            [r[f"cv95_{tag}"] - r[f"cv95_{tag}_ci"][0] for r in rows],
            [r[f"cv95_{tag}_ci"][1] - r[f"cv95_{tag}"] for r in rows],
        ]
    )


def application_figure(rows, path, source=""):
    n = np.array([r["N"] for r in rows])
    fig, ax = plt.subplots(figsize=(6.5, 5), layout="constrained")
    ax.loglog(n, [r["cv95_erlang"] for r in rows], "k-", label="Erlang closed form")
    ax.loglog(n, [r["inv_sqrt_N"] for r in rows], "k:", label=r"$1/\sqrt{\mathcal{N}}$")
    ax.loglog(n, [r["cv95_gaussian"] for r in rows], "k--", lw=0.8, label=r"$z_{0.95}/\sqrt{\mathcal{N}}$")
    ax.errorbar(
        n,
        [r["cv95_mc"] for r in rows],
        yerr=_bars(rows, "mc"),
        fmt="o",
        color="C0",
        label="Monte Carlo, exponential",
    )
    if "cv95_measured" in rows[0]:
        ax.errorbar(
            n * 1.05,
            [r["cv95_measured"] for r in rows],
            yerr=_bars(rows, "measured"),
            fmt="s",
            color="C3",
            label="Monte Carlo, measured",
        )
    style.log_axis(ax.xaxis)
    style.log_axis(ax.yaxis)
    ax.set_xlabel(r"grains under the frame $\mathcal{N} = L_f/D$")
    ax.set_ylabel(r"$CV_{95} = (p_{95} - \bar p)/\bar p$ (scatter of the frame pressure)")
    ax.set_title(
        "Buried rigid frame: 95 % scatter of its mean pressure"
        + (f"\nmeasured distribution: {source}" if source else "")
    )
    ax.legend(fontsize=7.5)
    style.save(fig, path)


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
    finite = [style.number(r[f"{q}_delta_over_se"]) for r in rows for q in quantities]
    finite = [v for v in finite if np.isfinite(v)]
    any_failed = len(finite) < len(rows) * len(quantities)
    y_top = max(3.0, 1.15 * max(finite, default=0.0)) / (0.8 if any_failed else 1.0)
    xs = [r["cpu_mean"] for r in rows]
    fig, axes = plt.subplots(
        len(knobs), len(quantities), figsize=(style.WIDTH, 2.45 * len(knobs) + 1.0), squeeze=False, layout="constrained"
    )
    labels = {}
    for i, knob in enumerate(knobs):
        sel = [r for r in rows if r["knob"] == knob]
        colour = ("C0", "C1", "C2", "C4", "C5", "C6", "C8", "C9")[i % 8]  # red (C3) is for failures
        for ax, (q, label) in zip(axes[i], quantities.items(), strict=True):
            x = [r["cpu_mean"] for r in sel]
            y = [style.number(r[f"{q}_delta_over_se"]) for r in sel]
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
            style.log_axis(ax.xaxis)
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
    style.header(
        fig, "Numerical knobs, one at a time around the defaults: shift of the ensemble mean against cost", handles, 4
    )
    style.freeze(fig)
    for ax, items in labels.items():
        style.place_labels(fig, ax, items)
    style.save(fig, path)
