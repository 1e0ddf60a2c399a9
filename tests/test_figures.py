"""Every figure of the report is readable: rendered on a small (M = 16) and a large
(M = 5000) synthetic ensemble, no two text labels overlap, no axis of a quantity that cannot be
negative shows negative values, every data panel has axis labels and says how many samples it shows.

The inputs are made here (hand-made continuum tensors, samples drawn as the hypothesis says, the
analysis' own point_analysis / convergence_rows / study_summary on them), not by
tests/synthetic_ensemble.py, so this file depends only on the figures' input layout.
KEEP_FIGURES=<dir> writes the rendered PNGs there to look at them.
"""

import os
import re
import warnings
from types import SimpleNamespace

import matplotlib
import numpy as np
import pandas as pd
import pytest
import xarray as xr

matplotlib.use("Agg")
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.text import Text

from granular import analysis, figures
from granular.figures import style
from granular.physics import continuum, gravity_fit

# continuum tensors (J/m, compression positive) of a Case-2-like scene: O under the footing, A and B
from granular.studies import application

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

# off-axis with their mirrors (σ_xz flips sign), and a packing sample at O
POINTS = {
    "O": ([0.0, 0.35], [[0.30, 0.0], [0.0, 0.80]]),
    "A": ([0.08, 0.35], [[0.25, -0.10], [-0.10, 0.60]]),
    "A_m": ([-0.08, 0.35], [[0.25, 0.10], [0.10, 0.60]]),
    "B": ([0.15, 0.35], [[0.20, -0.05], [-0.05, 0.40]]),
    "B_m": ([-0.15, 0.35], [[0.20, 0.05], [0.05, 0.40]]),
}
CFG = {"level": 0.95, "ks_mc": 0}
SIZES = (16, 5000)
QUANTITIES = {"porosity": "porosity", "K0": "K0", "sigma_zz_O": "Σ_zz at O"}
# axis labels of quantities that cannot be negative (probabilities, densities, errors, ratios |Δ|/SE,
# CV, cost, b and P, heights): a linear axis with such a label must not reach below 0
NON_NEGATIVE = re.compile(r"^P\(|P\(\|?Σ|PDF|probability|standard error|\|Δ\||CV|CPU|^b = |^P = |grains|^h \[")


def draw_tensors(rng, T_c, n, b_over_P=0.3):
    s1, s3, theta = continuum.principal_stresses(np.asarray(T_c, float))
    t11, t33 = rng.exponential(s1, n), rng.exponential(s3, n)
    t13 = rng.laplace(0.0, b_over_P * 0.5 * (s1 + s3), n)
    c, s = np.cos(theta), np.sin(theta)
    e3, e1 = np.array([c, s]), np.array([-s, c])
    return (
        t11[:, None, None] * np.outer(e1, e1)
        + t33[:, None, None] * np.outer(e3, e3)
        + t13[:, None, None] * (np.outer(e1, e3) + np.outer(e3, e1))
    )


def make_study(M, seed=0):
    """Everything the figure functions take, for an ensemble of M packings."""
    rng = np.random.default_rng([seed, M])
    samples, points = {}, {}
    for name, ((x, h), T_c) in list(POINTS.items()) + [("O_packing", POINTS["O"])]:
        n = 2 * M if name.endswith("_packing") else M
        T = draw_tensors(rng, T_c, n)
        samples[name] = T
        # per-sample continuum tensors (analysis.point_analysis): the same state for every packing
        E = np.broadcast_to(np.asarray(T_c, float), (n, 2, 2))
        entry = {"x": x, "h": h, "pooled": False, "packing_sample": name.endswith("_packing")}
        entry.update(analysis.point_analysis(T, {"surface": E}, "surface", CFG, seed))
        points[name] = entry
    hb = np.arange(0.01, 0.48, 0.02)
    H, gamma, K0 = 0.46, 2.05e4, 0.55
    szz = np.where(hb < H, gamma * (H - hb), np.nan) + rng.normal(0, 300, (M, hb.size))
    sxx = np.where(hb < H, K0 * gamma * (H - hb), np.nan) + rng.normal(0, 300, (M, hb.size))
    use = (hb > 0.03) & (hb < H - 0.05)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the band above the surface is all NaN
        prof = gravity_fit.ensemble_profile(hb, szz, sxx, 2600.0, 9.81, use)
        prof["loaded"] = {
            "zz": (np.nanmean(szz, 0) + 4e3 * np.exp(-(H - hb) / 0.1)).tolist(),
            "xx": (np.nanmean(sxx, 0) + 1e3 * np.exp(-(H - hb) / 0.1)).tolist(),
        }
    scene = {"scene": "case2", "case": 2, "n_runs": M, "n_ok": M, "failed_seeds": [], "points": points, "profile": prof}
    names = list(POINTS)
    # CPU s per packing as measured for the default run (README: 63–115 s): at M = 16 the cumulative
    # time spans less than a decade, where matplotlib's default log axis labels its minor ticks
    cpu = np.random.default_rng([seed, M, 1]).uniform(63, 115, M)
    stress = np.stack(
        [
            np.stack([samples[p][:, 0, 0], samples[p][:, 0, 1], samples[p][:, 1, 0], samples[p][:, 1, 1]], -1)
            for p in names
        ],
        1,
    )
    ds = xr.Dataset(
        {
            "status": ("run", np.array(["ok"] * M)),
            "cpu_time": ("run", cpu),
            "extensive_stress": (("run", "point", "component"), stress),
        },
        coords={"run": np.arange(1, M + 1), "point": names, "component": ["xx", "xz", "zx", "zz"]},
    )
    conv = pd.DataFrame(analysis.convergence_rows(ds, scene))
    out = SimpleNamespace(M=M, samples=samples, scene=scene, conv=conv)
    if M >= 5:  # the study-level inputs need fits at every point
        case1 = {"scene": "case1", "case": 1, "n_ok": M, "points": {"O": points["O"]}}
        out.b_P = analysis.study_summary({"case1": case1, "case2": scene}, [])["b_P"]
        zz = continuum.components(samples["O"], 0.0)["zz"]
        out.app = application.application_table([1, 2, 5, 10, 20, 50, 100], trials=300, empirical=zz)
        out.knobs = knob_rows(rng, M)
        out.run = packing_run(rng, 16 if M < 100 else 5000)
    return out


def knob_rows(rng, M):
    """Rows as knob_study.py makes them: the default setting appears in every knob's group at the
    same cost (the labels that piled up), one setting whose runs all failed (no value)."""
    default = {"safety_factor": 0.5, "unbalanced_force": 0.01, "kinetic_energy": 1e-6, "damping": 0.2}
    settings = {
        "safety_factor": [(0.3, 11.0), (0.5, 7.0), (0.7, 4.3), (0.9, 98.0)],
        "unbalanced_force": [(0.001, 11.2), (0.01, 7.0), (0.05, 6.5)],
        "kinetic_energy": [(1e-7, 7.7), (1e-6, 7.0), (1e-5, 6.8)],
        "damping": [(0.1, 3.7), (0.2, 7.0), (0.4, 8.0)],
    }
    rows = []
    for knob, vals in settings.items():
        for i, (v, cpu) in enumerate(vals):
            failed = knob == "safety_factor" and v == 0.9
            row = {
                "knob": knob,
                "value": v,
                "scene": f"knob_{knob}_{v:g}",
                "is_default": v == default[knob],
                "n_ok": 0 if failed else M - (v == 0.05),
                "n_failed": M if failed else int(v == 0.05),
                "cpu_mean": cpu,
            }
            for q in QUANTITIES:
                row[f"{q}_delta_over_se"] = np.nan if failed else (0.0 if i == 0 else float(rng.uniform(0, 3)))
            rows.append(row)
    return rows


def packing_run(rng, n):
    side = int(np.ceil(np.sqrt(n)))
    r = 0.5 / side / 2
    i = np.arange(n)
    x = -0.25 + r + 2 * r * (i % side) + rng.uniform(-0.1, 0.1, n) * r
    h = r + 2 * r * (i // side)
    stress = np.zeros((n, 2, 2))
    stress[:, 1, 1] = rng.exponential(1.0, n) * (h.max() + r - h) * 2e4 * (2 * r) ** 2
    meta = {"box": {"x_min": -0.25, "x_max": 0.25, "floor_h": 0.0}, "seed": 1}
    return SimpleNamespace(x=x, h=h, r=np.full(n, r), stress=stress, meta=meta, contacts=None), np.full(n, (2 * r) ** 2)


@pytest.fixture(scope="module", params=SIZES, ids=[f"M{m}" for m in SIZES])
def study(request):
    return make_study(request.param)


@pytest.fixture
def rendered(monkeypatch, tmp_path):
    """Calls a figure function and returns its figure, drawn at the size it is saved."""
    figs = []
    save = style.save

    def keep(fig, path):
        fig.set_dpi(110)
        fig.canvas.draw()
        figs.append(fig)
        save(fig, path)

    monkeypatch.setattr(style, "save", keep)

    def render(name, fn, *args, **kwargs):
        keep_dir = os.environ.get("KEEP_FIGURES")
        path = os.path.join(keep_dir, f"{name}.png") if keep_dir else str(tmp_path / f"{name}.png")
        fn(*args, path=path, **kwargs)
        assert figs, f"{name}: nothing saved"
        fig = figs.pop()
        FigureCanvasAgg(fig)  # _save closed it: give it a canvas again to measure the texts
        fig.set_dpi(110)
        fig.canvas.draw()
        return fig

    return render


# ---------------------------------------------------------------------------------------------- #
# what is checked
# ---------------------------------------------------------------------------------------------- #
def _drawn_ticks(axis):
    return axis._update_ticks()  # the ticks inside the view interval: the ones drawn


def text_artists(fig):
    """(description, Text) of every non-empty, visible text of the figure."""
    out, seen = [], set()

    def add(what, t):
        if isinstance(t, Text) and id(t) not in seen and t.get_visible() and t.get_text().strip():
            seen.add(id(t))
            out.append((what, t))

    for t in fig.texts:
        add("figure text", t)
    for attr in ("_suptitle", "_supxlabel", "_supylabel"):
        add(attr, getattr(fig, attr, None))
    for leg in fig.legends:
        for t in leg.get_texts():
            add("figure legend", t)
        add("figure legend title", leg.get_title())
    for k, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        tag = f"axes {k} ({ax.get_title()[:30]!r})"
        for t in (ax.title, ax._left_title, ax._right_title):
            add(f"{tag} title", t)
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            if not (ax.axison and axis.get_visible()):  # set_axis_off: ticks and labels not drawn
                continue
            add(f"{tag} {name}label", axis.label)
            add(f"{tag} {name} offset", axis.offsetText)
            for tick in _drawn_ticks(axis):
                add(f"{tag} {name}tick", tick.label1)
                add(f"{tag} {name}tick", tick.label2)
        for t in ax.texts:
            add(f"{tag} text", t)
        leg = ax.get_legend()
        if leg is not None:
            for t in leg.get_texts():
                add(f"{tag} legend", t)
            add(f"{tag} legend title", leg.get_title())
    return out


def overlaps(fig, gap=2.0):
    """Pairs of texts whose boxes overlap or come closer than `gap` pixels (labels that touch, like
    "3×10²4×10²", run into each other for a reader)."""
    renderer = fig.canvas.get_renderer()
    # Text.get_window_extent: an annotation's own text box, without its leader line
    boxes = [(what, t.get_text(), Text.get_window_extent(t, renderer)) for what, t in text_artists(fig)]
    boxes = [b for b in boxes if b[2].width > 0 and b[2].height > 0]
    bad = []
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            a, b = boxes[i][2], boxes[j][2]
            w = min(a.x1, b.x1) - max(a.x0, b.x0)
            h = min(a.y1, b.y1) - max(a.y0, b.y0)
            if w > -gap and h > -gap:
                bad.append((boxes[i][:2], boxes[j][:2]))
    return bad


def data_axes(fig):
    """The panels that show data (not colorbars, not switched-off axes)."""
    return [
        ax
        for ax in fig.axes
        if ax.get_visible() and ax.axison and not hasattr(ax, "_colorbar") and ax.get_label() != "<colorbar>"
    ]


def negative_axes(fig):
    bad = []
    for ax in data_axes(fig):
        for name, axis, lim, scale in (
            ("x", ax.xaxis, ax.get_xlim(), ax.get_xscale()),
            ("y", ax.yaxis, ax.get_ylim(), ax.get_yscale()),
        ):
            label = axis.label.get_text()
            if scale != "log" and NON_NEGATIVE.search(label) and min(lim) < 0:
                bad.append((ax.get_title()[:40], name, label, lim))
    return bad


def unlabelled_axes(fig):
    return [
        (ax.get_title()[:40], name)
        for ax in data_axes(fig)
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis))
        if not axis.label.get_text().strip()
    ]


def panels_without_M(fig):
    return [ax.get_title()[:40] for ax in data_axes(fig) if not re.search(r"\b[Mn] = ", ax.get_title())]


def check(fig, name, count=True):
    problems = {
        "overlapping texts": overlaps(fig),
        "negative axis of a non-negative quantity": negative_axes(fig),
        "panel without axis label": unlabelled_axes(fig),
    }
    if count:
        problems["panel title without M (or n)"] = panels_without_M(fig)
    problems = {k: v for k, v in problems.items() if v}
    assert not problems, f"{name}: {problems}"


# ---------------------------------------------------------------------------------------------- #
# the figures
# ---------------------------------------------------------------------------------------------- #
def test_distribution_figure(study, rendered):
    pts = {k: v for k, v in study.samples.items()}
    fig = rendered(f"pdfs_M{study.M}", figures.pdf_figure, pts, study.scene, 40)
    check(fig, "pdf_figure")
    if study.M < 100:
        # a small ensemble: every sample is drawn (a tail plot), not binned into a few dots
        for ax in data_axes(fig):
            n = max((len(line.get_xdata()) for line in ax.get_lines()), default=0)
            assert n >= study.M, (ax.get_title(), n)


def test_profile_figure(study, rendered):
    check(rendered(f"profile_M{study.M}", figures.profile_figure, study.scene), "profile_figure")


def test_convergence_figure(study, rendered):
    check(rendered(f"error_vs_cpu_M{study.M}", figures.convergence_figure, study.conv, "case2"), "convergence_figure")


def test_bp_figure(study, rendered):
    check(
        rendered(f"b_vs_P_M{study.M}", figures.bp_figure, study.b_P, m={"case1": study.M, "case2": study.M}),
        "bp_figure",
    )


def test_application_figure(study, rendered):
    check(
        rendered(
            f"application_M{study.M}", figures.application_figure, study.app, source=f"case1:O Σ_zz, M = {study.M}"
        ),
        "application_figure",
    )


def test_packing_figure(study, rendered):
    run, area = study.run
    fig = rendered(
        f"packing_M{study.M}",
        figures.packing_figure,
        run,
        area,
        [("O", 0.0, 0.1), ("A", 0.08, 0.1), ("A_m", -0.08, 0.1)],
        title="case1, seed 1: cell stress σ_zz = Σ_zz/V^m (one packing)",
    )
    check(fig, "packing_figure", count=False)


def test_knob_figure(study, rendered):
    fig = rendered(f"knobs_M{study.M}", figures.knob_figure, study.knobs, QUANTITIES)
    check(fig, "knob_figure")
    notes = [t.get_text() for ax in data_axes(fig) for t in ax.texts]
    assert any(re.search(r"0/\d+ runs finished", t) for t in notes), notes  # the failed setting's own note
    assert any(re.search(r"\(1/\d+ failed\)", t) for t in notes), notes  # a partly failed one


def test_notice_figure(rendered):
    fig = rendered("notice", figures.notice_figure, "case2: no successful run (failed seeds [1, 2, 3])")
    check(fig, "notice_figure", count=False)


@pytest.mark.parametrize("M", [1, 2, 3, 8])
def test_tiny_ensembles(M, rendered):
    """The smoke run's sizes (Case 2 of the default config has one packing): the scene figures still
    say what they show and nothing collides."""
    study = make_study(M)
    check(rendered(f"pdfs_M{M}", figures.pdf_figure, study.samples, study.scene, 40), "pdf_figure")
    check(rendered(f"profile_M{M}", figures.profile_figure, study.scene), "profile_figure")
    check(
        rendered(f"error_vs_cpu_M{M}", figures.convergence_figure, study.conv, "case2"),
        "convergence_figure",
        count=M >= 3,
    )


def test_one_packing_scene(rendered):
    """A stability scene (one packing, no packing sample): notices, not empty grids."""
    study = make_study(1)
    samples = {k: v for k, v in study.samples.items() if not k.endswith("_packing")}
    scene = dict(study.scene, points={k: v for k, v in study.scene["points"].items() if k in samples})
    fig = rendered("pdfs_one_packing", figures.pdf_figure, samples, scene, 40)
    check(fig, "pdf_figure", count=False)
    assert not data_axes(fig) and "too few" in fig.axes[0].texts[0].get_text()


# ---------------------------------------------------------------------------------------------- #
# Case 2's response (analysis/response.py's rows on a synthetic ensemble)
# ---------------------------------------------------------------------------------------------- #
def response_study(M, seed=0):
    """The response figures' inputs for M packings: load fractions near 0.9, band means scattered
    about the strip load, lattice angles within ±5°, exponential-like force densities."""
    from granular.analysis import response

    rng = np.random.default_rng([seed, M, 7])
    slab_h, band_h, xbin = [0.15, 0.25, 0.35, 0.40], [0.25, 0.35, 0.40], (np.arange(50) + 0.5) * 0.01
    frac = rng.normal(0.9, 0.15, (M, len(slab_h)))
    xx, zz, xz = continuum.strip_load_stress(xbin[None, :], 0.46 - np.array(band_h)[:, None], 44400.0, 0.0225)
    model = np.stack([xx, xz, xz, zz], -1)[None] * np.ones((M, 1, 1, 1))
    delta = model * rng.exponential(1.0, model.shape)
    fbin = 0.125 + 0.25 * np.arange(24)
    arr = {
        "seed": np.arange(1, M + 1),
        "slab_h": np.array(slab_h),
        "thickness": 0.05,
        "load_fraction": frac,
        "force": 2000 * frac,
        "total_force": 2000 * frac + 4000,
        "footing_force": np.full(M, 2000.0),
        "band_h": np.array(band_h),
        "half_height": 0.01,
        "xbin_x": xbin,
        "bin_width": 0.01,
        "band_stress": delta + 5000.0,
        "band_delta_stress": delta,
        "band_count": np.full((M, 3, 50), 8.0),
        "region": {k: rng.uniform(0, 1, (M, 2)) for k in response.REGION_KEYS},
        "force_pdf": np.exp(-fbin)[None, None] * rng.uniform(0.5, 1.5, (M, 2, 24)),
        "fbin_f": fbin,
    }
    arr["region"]["lattice_angle"] = rng.uniform(-5, 5, (M, 2))
    load = response.load_rows(arr, fraction=np.full((M, len(slab_h)), 0.95))
    profile = response.profile_rows(arr, model, model + 5000.0)
    stress = {p: rng.exponential(0.3, M) for p in ("O", "A", "A_m")}
    return SimpleNamespace(M=M, arr=arr, load=load, profile=profile, stress=stress, pdf=response.force_pdf_mean(arr))


@pytest.mark.parametrize("M", [1, 16, 5000])
def test_response_figures(M, rendered):
    study = response_study(M)
    check(rendered(f"load_by_depth_M{M}", figures.load_by_depth_figure, study.load, study.arr, "case2"), "load")
    check(rendered(f"response_profile_M{M}", figures.response_profile_figure, study.profile, "case2"), "profile")
    angle = study.arr["region"]["lattice_angle"][:, 0]
    expected = {"O": 0.35, "A": 0.18, "A_m": 0.18}
    fig = rendered(
        f"structure_M{M}",
        figures.structure_figure,
        angle,
        study.stress,
        expected,
        study.pdf,
        study.arr["fbin_f"],
        "case2",
    )
    check(fig, "structure")
