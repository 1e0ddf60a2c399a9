"""Figure of the Case 2 protocol study (src/granular/studies/protocols.py): the stopped state against the push
speed, with the other protocols (fix-then-rest, held at 2a·p) beside the speed axis."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from granular.studies.protocols import speed_chain, stopped_at_first_reach

PANELS = (
    ("settlement_mm", "settlement at the stop (mm)"),
    ("load_over_target", "footing force / 2a·p at the end"),
    ("footing_steps", "footing-stage steps"),
    ("kinetic_energy", "kinetic energy at the end (J/m)"),
)
POINT_COLOURS = {"O": "tab:blue", "A": "tab:orange", "B": "tab:green"}


def _plot(ax, chain, others, key, colour="k", label=None, offset=1.0):
    v = np.array([r["push_speed"] for r in chain]) * 100 * offset
    y = np.array([r.get(key, np.nan) for r in chain], float)
    se = np.array([r.get(f"{key}_se", np.nan) for r in chain], float)
    ax.errorbar(v, y, yerr=se, fmt="o-", color=colour, ms=4, capsize=2, label=label)
    for k, r in enumerate(others):
        x = (v.max() if len(v) else 1.0) * 2.2 * (1.35**k) * offset
        ax.errorbar([x], [r.get(key, np.nan)], yerr=[r.get(f"{key}_se", np.nan)], fmt="s", color=colour, ms=4)


def protocol_figure(rows, points, diameter, path):
    """Panels: the stopped state (settlement with the 0.2 D line, load, steps, kinetic energy) and
    Σ_zz, Σ_xx, Σ_xz at each point (mean ± SE; dashed: the continuum's expected value) against v."""
    chain, others = speed_chain(rows), [r for r in rows if not stopped_at_first_reach(r)]
    fig, axes = plt.subplots(2, 4, figsize=(15, 7), constrained_layout=True)
    for ax, (key, title) in zip(axes[0], PANELS, strict=True):
        _plot(ax, chain, others, key)
        ax.set_title(title, fontsize=9)
        if key == "settlement_mm":
            ax.axhline(0.2 * diameter * 1e3, color="r", lw=0.8, ls=":", label="0.2 D")
            ax.legend(fontsize=7)
        if key in ("footing_steps", "kinetic_energy"):
            ax.set_yscale("log")
    for ax, c in zip(axes[1][:3], ("zz", "xx", "xz"), strict=True):
        for k, point in enumerate(points):
            colour = POINT_COLOURS.get(point, f"C{k}")
            _plot(ax, chain, others, f"{point}_{c}", colour, point, offset=1.0 + 0.04 * k)
            expected = [r.get(f"{point}_{c}_expected", np.nan) for r in chain]
            if chain:
                v = np.array([r["push_speed"] for r in chain]) * 100
                ax.plot(v, expected, ls="--", color=colour, lw=0.9)
        ax.set_title(f"Σ_{c} at the points (J/m; dashed: continuum)", fontsize=9)
        ax.legend(fontsize=7)
    names = "; ".join(f"■ {k + 1}: {r['scene']}" for k, r in enumerate(others))
    axes[1][3].axis("off")
    axes[1][3].text(0, 0.9, "squares right of the speeds:\n" + names.replace("; ", "\n"), fontsize=8, va="top")
    for ax in list(axes[0]) + list(axes[1][:3]):
        ax.set_xscale("log")
        ax.set_xlabel("push speed (cm/s)", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle("Case 2: the footing stopped at the first reach of 2a·p, against the push speed", fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)
