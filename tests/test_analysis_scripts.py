"""The analysis end to end on synthetic ensembles (tests/synthetic_ensemble.py): the core functions
directly, then the Snakemake scripts themselves run with a stand-in `snakemake` object."""

import json
import runpy
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "workflow" / "scripts"

import synthetic_ensemble as synth  # noqa: E402
from granular import analysis  # noqa: E402

N_RUNS = 400


def analysis_config():
    """The schema's defaults, made lighter for the tests."""
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "analysis.schema.yaml").read_text())
    cfg = {k: v["default"] for k, v in schema["properties"].items() if "default" in v}
    cfg["application"] = {k: v["default"] for k, v in schema["properties"]["application"]["properties"].items()}
    cfg.update(ks_mc=49)
    cfg["application"].update(n_values=[1, 5, 20], trials=2000)
    return cfg


@pytest.fixture(scope="module")
def ensembles(tmp_path_factory):
    d = tmp_path_factory.mktemp("synthetic")
    paths = {
        "case1": synth.write_ensemble(d / "case1.nc", "case1", N_RUNS, seed=1, packing_sample=300),
        "case2": synth.write_ensemble(d / "case2.nc", "case2", N_RUNS, seed=2),
    }
    return paths


@pytest.fixture(scope="module")
def results(ensembles):
    cfg = analysis_config()
    out = {}
    for scene, path in ensembles.items():
        with xr.open_dataset(path) as ds:
            ds.load()
        out[scene] = analysis.scene_analysis(ds, cfg)
    return out


@pytest.mark.quick
def test_scene_analysis_finds_the_hypothesis(results):
    """The synthetic ensembles follow the hypothesis exactly (per packing, load at the surface, in the
    physical (x, h-up) frame; tests/synthetic_ensemble.py, an implementation independent of
    continuum.py), so with the default load_level "surface" every mean test must hold and the
    predicted distributions must fit."""
    assert results["case2"]["load_level"] == "surface" and results["case1"]["load_level"] is None
    n_tests = 0
    for scene, res in results.items():
        assert res["n_ok"] == N_RUNS - 1 and res["failed_seeds"] == [3]
        assert res["H"] == pytest.approx(synth.TRUTH["H"], abs=0.002)
        assert res["profile"]["r2"] > 0.99 and res["profile"]["K0"] == pytest.approx(synth.TRUTH["K0"], abs=0.02)
        assert res["parameters"]["correlation"]["H-gamma"] < -0.9  # γH fixed by the weight
        for name, p in res["points"].items():
            for c in analysis.ALL_COMPONENTS:
                t = p["components"][c]["mean_test"]
                # 4 SE of the paired difference (|t| < 4); over the 54 tests here P(any |t| > 4) < 0.5 %
                assert abs(t["t"]) < 4, (scene, name, c, t)
                assert t["size"] == pytest.approx(0.05)
                n_tests += 1
            for c in ("11", "33", "13"):
                e = p["components"][c]
                assert e["fit"]["predicted"]["ks_pvalue"] > 1e-3, (scene, name, c)
            assert p["components"]["13"]["families"]["best"] == "laplace"
            assert abs(p["rotation"]["difference_deg"]) < 8, (scene, name)
    assert n_tests == 54
    assert "O_packing" in results["case1"]["points"] and "A+A_m" in results["case2"]["points"]
    pts = results["case2"]["points"]
    # mirror: the continuum shear flips sign
    assert pts["A_m"]["components"]["xz"]["expected"] == pytest.approx(
        -pts["A"]["components"]["xz"]["expected"], rel=0.05
    )
    # the physical sign in the data's frame: right of the footing σ_xh < 0, the samples agree (4 SE)
    for name, sign in (("A", -1), ("B", -1), ("A_m", 1), ("B_m", 1)):
        e = pts[name]["components"]["xz"]
        assert np.sign(e["expected"]) == sign and sign * e["sample_mean"] > 4 * e["standard_error"], name
    assert not results["case2"]["boundary_check"]["ok"]  # the study's box: floor at ≈ 0.06 p
    assert results["case1"]["settlement"] is None
    assert results["case2"]["settlement"]["settlement"]["mean"] == pytest.approx(synth.SETTLEMENT)


@pytest.mark.quick
def test_expected_values_are_per_packing(ensembles, results):
    """Oracle: the per-run variables of ensemble.nc and the closed-form gravity stress. Case 1 at O:
    one packing's expected Σ_zz is γ_i(H_i − h)V^c; the interval is the central 95 % of those, the
    expected ensemble mean their mean with SE sd/√n."""
    with xr.open_dataset(ensembles["case1"]) as ds:
        ok = ds["status"].values == "ok"
        zz = ds["gamma"].values[ok] * (ds["H"].values[ok] - 0.10) * synth.TRUTH["vc"]
    e = results["case1"]["points"]["O"]["components"]["zz"]
    assert e["expected"] == pytest.approx(zz.mean(), rel=1e-12)
    assert e["expected_se"] == pytest.approx(zz.std(ddof=1) / np.sqrt(len(zz)), rel=1e-9)
    assert e["interval"] == pytest.approx(list(np.quantile(zz, [0.025, 0.975])), rel=1e-12)
    assert e["sd_expected"] == pytest.approx(zz.std(ddof=1), rel=1e-9)
    # the one-packing interval is much wider than the ensemble mean's uncertainty
    assert e["interval"][1] - e["interval"][0] > 10 * 2 * 1.96 * e["expected_se"]
    assert "levels" not in e  # Case 1: no load, no load level


@pytest.mark.quick
def test_load_level_base_side_by_side_and_selected(ensembles, results):
    """Both load levels are in every Case 2 entry; `load_level: base` only changes which the tests use.
    The synthetic load sits at the surface, the footing base 3 D below it: with the load at the base
    the expected Σ_zz at O is about 30 % higher, far outside the sample mean (the test rejects)."""
    cfg = dict(analysis_config(), load_level="base")
    with xr.open_dataset(ensembles["case2"]) as ds:
        ds.load()
    base = analysis.scene_analysis(ds, cfg)
    assert base["load_level"] == "base" and base["load_levels"] == ["surface", "base"]
    surf = results["case2"]["points"]["O"]["components"]["zz"]
    e = base["points"]["O"]["components"]["zz"]
    assert e["levels"]["surface"]["expected"] == pytest.approx(surf["levels"]["surface"]["expected"], rel=1e-12)
    assert e["levels"]["base"]["expected"] == pytest.approx(surf["levels"]["base"]["expected"], rel=1e-12)
    assert e["expected"] == e["levels"]["base"]["expected"]
    assert surf["expected"] == surf["levels"]["surface"]["expected"]
    assert e["levels"]["base"]["expected"] > 1.2 * e["levels"]["surface"]["expected"]
    assert e["mean_test"]["pass"] is False and e["mean_test"]["pvalue"] < 1e-3
    assert surf["mean_test"]["pass"] is True and surf["levels"]["base"]["mean_test"]["pvalue"] < 1e-3
    assert set(base["points"]["A"]["continuum_by_level"]) == {"surface", "base"}
    rows = [r for r in analysis.component_rows({"case2": base}) if r["point"] == "O" and r["component"] == "zz"]
    assert rows[0]["load_level"] == "base" and rows[0]["expected"] == rows[0]["expected_base"]
    assert rows[0]["expected_surface"] == pytest.approx(surf["expected"])


@pytest.mark.quick
def test_settlement_block_when_the_variables_exist(ensembles):
    with xr.open_dataset(ensembles["case2"]) as ds:
        ds.load()
    n = ds.sizes["run"]
    start = ds["H"].values + 0.001
    ds["footing_start_h"] = ("run", start)
    ds["settlement"] = ("run", start - ds["footing_bottom_h"].values)
    res = analysis.scene_analysis(ds, analysis_config())
    ok = ds["status"].values == "ok"
    want = (start - ds["footing_bottom_h"].values)[ok]
    block = res["settlement"]["settlement"]
    assert block["n"] == n - 1 and block["mean"] == pytest.approx(want.mean())
    assert block["sd"] == pytest.approx(want.std(ddof=1))
    assert block["interval"] == pytest.approx(list(np.quantile(want, [0.025, 0.975])))
    assert res["settlement"]["mean_over_D"] == pytest.approx(want.mean() / 0.01)
    assert res["settlement"]["footing_start_h"]["mean"] == pytest.approx(start[ok].mean())
    row = analysis.scene_rows({"case2": res})[0]
    assert row["settlement_mean"] == pytest.approx(want.mean()) and row["load_level"] == "surface"


@pytest.mark.quick
def test_study_summary_bp_regression(results):
    summary = analysis.study_summary(results, [], 0.95)
    reg = summary["b_P"]["regression"]
    assert reg["n"] == 7  # case1: O, O_packing; case2: O, A, B, A_m, B_m (pooled left out)
    # synthetic b = 0.3 P exactly (Laplace scale = 0.3 P)
    assert reg["slope"] == pytest.approx(0.3, abs=0.06)
    assert reg["phi_star_deg"] == pytest.approx(np.degrees(np.arctan(0.3)), abs=3.5)
    rows = analysis.component_rows(results)
    assert {r["component"] for r in rows} == set(analysis.ALL_COMPONENTS)
    assert len(analysis.scene_rows(results)) == 2 and analysis.rotation_rows(results)


def _sm(inputs, outputs, log, params=None, wildcards=None, rule="test"):
    """The `snakemake` object a script gets: its input and output are Snakemake's named lists (files
    by name and in order; granular.io.snakemake_job.start goes through the outputs)."""
    from snakemake.iocontainers import Namedlist

    return SimpleNamespace(
        input=Namedlist(fromdict=inputs),
        output=Namedlist(fromdict=outputs),
        log=[str(log)],
        params=SimpleNamespace(**(params or {})),
        wildcards=SimpleNamespace(**(wildcards or {})),
        rule=rule,
    )


def _run(script, sm):
    stderr = sys.stderr
    try:
        runpy.run_path(str(SCRIPTS / script), init_globals={"snakemake": sm}, run_name="__main__")
    finally:
        sys.stderr = stderr


@pytest.mark.slow  # every analysis script on four synthetic ensembles: a minute
def test_scripts_end_to_end(ensembles, tmp_path):
    cfg = analysis_config()
    cfg["application"]["scene"] = "case1"
    analyses = []
    for scene, path in ensembles.items():
        out = {"analysis": str(tmp_path / f"{scene}.json"), "convergence": str(tmp_path / f"{scene}_conv.csv")}
        _run(
            "analyse_scene.py",
            _sm({"ensemble": str(path)}, out, tmp_path / f"{scene}.log", {"analysis": cfg}, {"scene": scene}),
        )
        analyses.append(out["analysis"])
        figs = {k: str(tmp_path / f"{scene}_{k}.png") for k in ("pdfs", "profile", "convergence")}
        _run(
            "plot_scene.py",
            _sm(
                {"ensemble": str(path), "analysis": out["analysis"], "convergence": out["convergence"]},
                figs,
                tmp_path / f"{scene}_plot.log",
                {"analysis": cfg},
                {"scene": scene},
            ),
        )
        for f in figs.values():
            assert Path(f).stat().st_size > 10_000
    app = {"json": str(tmp_path / "application.json"), "table": str(tmp_path / "application.csv")}
    _run(
        "run_application.py",
        _sm(
            {"ensemble": str(ensembles["case1"]), "analysis": analyses[0]}, app, tmp_path / "app.log", {"analysis": cfg}
        ),
    )
    # the measured sample is taken in the frame the scene's analysis uses at that point
    point = json.loads(Path(analyses[0]).read_text())["points"][cfg["application"]["point"]]
    assert json.loads(Path(app["json"]).read_text())["frame_theta"] == point["frame_theta"]
    tables = {
        k: str(tmp_path / f"{k}.csv")
        for k in ("components", "scenes", "rotation", "k0_drivers", "bp_points", "bp_regression")
    }
    _run(
        "summarise.py",
        _sm(
            {"scenes": analyses, "application": app["json"], "targets": []},  # no scene with a target
            {"summary": str(tmp_path / "summary.json"), **tables},
            tmp_path / "sum.log",
            {"analysis": cfg},
        ),
    )
    summary = json.loads((tmp_path / "summary.json").read_text())  # strict JSON: NaN written as null
    assert set(summary["scenes"]) == {"case1", "case2"}
    comp = summary["scenes"]["case2"]["points"]["A"]["components"]["11"]
    for key in (
        "expected",
        "expected_se",
        "interval",
        "sample_mean",
        "standard_error",
        "n",
        "fit",
        "families",
        "mean_test",
        "levels",
    ):
        assert key in comp
    assert set(comp["levels"]) == {"surface", "base"} and summary["scenes"]["case2"]["load_level"] == "surface"
    import pandas as pd

    table = pd.read_csv(tables["components"])
    for col in (
        "load_level",
        "expected",
        "expected_se",
        "t",
        "t_pvalue",
        "t_pass",
        "mean_ratio",
        "test_method",
        "expected_surface",
        "expected_base",
        "interval_lo_base",
        "t_pvalue_base",
    ):
        assert col in table.columns, col
    assert "inside" not in table.columns
    # normal components are tested on the log ratio of the means, the shear on the differences
    normal, shear = table[table.component.isin(["11", "zz"])], table[table.component.isin(["13", "xz"])]
    assert normal.test_method.str.startswith("t test of log").all() and (normal.mean_ratio > 0).all()
    assert (shear.test_method == "t test of the differences").all() and shear.mean_ratio.isna().all()
    assert len(summary["application"]) == 3
    figs = {"bp": str(tmp_path / "bp.png"), "application": str(tmp_path / "app.png")}
    _run("plot_study.py", _sm({"summary": str(tmp_path / "summary.json")}, figs, tmp_path / "study.log"))
    for f in figs.values():
        assert Path(f).stat().st_size > 10_000


@pytest.mark.quick
def test_packing_picture(tmp_path):
    """A small hand-made run file (hexagonal stack of disks) drawn by plot_packing.py."""
    rng = np.random.default_rng(0)
    r = 0.01
    xs, hs = [], []
    for row in range(15):
        for col in range(25):
            xs.append(-0.24 + col * 2 * r + (r if row % 2 else 0))
            hs.append(r + row * np.sqrt(3) * r)
    n = len(xs)
    stress = np.zeros((n, 2, 2))
    stress[:, 1, 1] = rng.exponential(1.0, n) * (0.3 - np.array(hs))
    stress[:, 0, 0] = 0.5 * stress[:, 1, 1]
    meta = {"format_version": 2, "status": "ok", "seed": 1, "box": {"x_min": -0.25, "x_max": 0.26, "floor_h": 0.0}}
    path = tmp_path / "1.npz"
    np.savez(
        path,
        meta=np.array(json.dumps(meta)),
        id=np.arange(n, dtype=np.int64),
        x=np.array(xs),
        h=np.array(hs),
        r=np.full(n, r),
        stress=stress,
        n_contacts=np.full(n, 4, dtype=np.int32),
    )
    png = tmp_path / "packing.png"
    _run(
        "plot_packing.py",
        _sm(
            {"run": str(path)},
            {"png": str(png)},
            tmp_path / "p.log",
            {"measurement": {"points": {"O": [0.0, 0.1], "A": [0.08, 0.1]}, "mirror": True}, "mean_diameter": 2 * r},
            {"scene": "synthetic"},
        ),
    )
    assert png.stat().st_size > 10_000


@pytest.mark.quick
def test_a_footing_force_of_the_wrong_sign_is_refused(ensembles):
    """The run file stores the force by the grains on the footing (> 0, yade/FORMAT.md); the analysis
    must not take abs() of a file made with the other convention."""
    with xr.open_dataset(ensembles["case2"]) as ds:
        ds.load()
    ds["footing_force"] = -ds["footing_force"]
    with pytest.raises(ValueError, match="footing_force must be > 0"):
        analysis.scene_analysis(ds, analysis_config())


@pytest.mark.quick
def test_the_response_script_says_so_for_a_dataset_without_the_response(tmp_path):
    """An ensemble.nc written before the response (format ensemble-2: no slab, band or region
    variables) gets notice figures and one-line tables, not an error."""
    analysis_path = tmp_path / "case2.json"
    analysis_path.write_text(json.dumps({"failed_seeds": [3], "points": {}}))
    names = ("load", "profile", "structure")
    out = {f"{n}_table": str(tmp_path / f"{n}.csv") for n in names}
    out.update({f"{n}_figure": str(tmp_path / f"{n}.png") for n in names})
    cfg = {"analysis": {"level": 0.95, "load_level": "surface"}}
    ensemble = synth.write_ensemble(tmp_path / "case2.nc", "case2", 4, seed=2)
    sm = _sm({"ensemble": str(ensemble), "analysis": str(analysis_path)}, out, tmp_path / "r.log", cfg)
    sm.wildcards.scene = "case2"
    _run("response_scene.py", sm)
    for n in names:
        assert "no successful Case 2 run with a response" in Path(out[f"{n}_table"]).read_text()
        assert Path(out[f"{n}_figure"]).stat().st_size > 1000
