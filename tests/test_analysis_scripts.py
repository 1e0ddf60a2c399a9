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
sys.path.insert(0, str(SCRIPTS))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import synthetic_ensemble as synth  # noqa: E402
from granular import analysis  # noqa: E402

N_RUNS = 400


def analysis_config():
    """The schema's defaults, made lighter for the tests."""
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "analysis.schema.yaml").read_text())
    cfg = {k: v["default"] for k, v in schema["properties"].items() if "default" in v}
    cfg["application"] = {k: v["default"] for k, v in schema["properties"]["application"]["properties"].items()}
    cfg.update(ks_mc=49, expected_mc=1000, rotation_bootstrap=200)
    cfg["application"].update(n_values=[1, 5, 20], trials=2000)
    return cfg


@pytest.fixture(scope="module")
def ensembles(tmp_path_factory):
    d = tmp_path_factory.mktemp("synthetic")
    paths = {"case1": synth.write_ensemble(d / "case1.nc", "case1", N_RUNS, seed=1, packing_sample=300),
             "case2": synth.write_ensemble(d / "case2.nc", "case2", N_RUNS, seed=2)}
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


def test_scene_analysis_finds_the_hypothesis(results):
    for scene, res in results.items():
        assert res["n_ok"] == N_RUNS - 1 and res["failed_seeds"] == [3]
        assert res["H"] == pytest.approx(synth.TRUTH["H"], abs=0.002)
        assert res["profile"]["r2"] > 0.99 and res["profile"]["K0"] == pytest.approx(synth.TRUTH["K0"], abs=0.02)
        for name, p in res["points"].items():
            for c in ("11", "33", "13"):
                e = p["components"][c]
                assert e["fit"]["predicted"]["ks_pvalue"] > 1e-3, (scene, name, c)
                dev = abs(e["sample_mean"] - e["expected"])
                assert dev < 4 * e["standard_error"] + (e["interval"][1] - e["interval"][0]), (scene, name, c)
            assert p["components"]["13"]["families"]["best"] == "laplace"
            assert abs(p["rotation"]["difference_deg"]) < 8, (scene, name)
    assert "O_packing" in results["case1"]["points"] and "A+A_m" in results["case2"]["points"]
    # mirror: the continuum shear flips sign
    pts = results["case2"]["points"]
    assert pts["A_m"]["components"]["xz"]["expected"] == pytest.approx(-pts["A"]["components"]["xz"]["expected"],
                                                                       rel=0.05)
    assert not results["case2"]["boundary_check"]["ok"]     # the brief's box: floor at ≈ 0.06 p


def test_study_summary_bp_regression(results):
    summary = analysis.study_summary(results, [], 0.95)
    reg = summary["b_P"]["regression"]
    assert reg["n"] == 7          # case1: O, O_packing; case2: O, A, B, A_m, B_m (pooled left out)
    # synthetic b = 0.3 P exactly (Laplace scale = 0.3 P)
    assert reg["slope"] == pytest.approx(0.3, abs=0.06)
    assert reg["phi_star_deg"] == pytest.approx(np.degrees(np.arctan(0.3)), abs=3.5)
    rows = analysis.component_rows(results)
    assert {r["component"] for r in rows} == set(analysis.ALL_COMPONENTS)
    assert len(analysis.scene_rows(results)) == 2 and analysis.rotation_rows(results)


def _sm(inputs, outputs, log, params=None, wildcards=None, rule="test"):
    return SimpleNamespace(input=SimpleNamespace(**inputs), output=SimpleNamespace(**outputs), log=[str(log)],
                           params=SimpleNamespace(**(params or {})), wildcards=SimpleNamespace(**(wildcards or {})),
                           rule=rule)


def _run(script, sm):
    stderr = sys.stderr
    try:
        runpy.run_path(str(SCRIPTS / script), init_globals={"snakemake": sm}, run_name="__main__")
    finally:
        sys.stderr = stderr


def test_scripts_end_to_end(ensembles, tmp_path):
    cfg = analysis_config()
    cfg["application"]["scene"] = "case1"
    analyses = []
    for scene, path in ensembles.items():
        out = {"analysis": str(tmp_path / f"{scene}.json"), "convergence": str(tmp_path / f"{scene}_conv.csv")}
        _run("analyse_scene.py", _sm({"ensemble": str(path)}, out, tmp_path / f"{scene}.log",
                                     {"analysis": cfg}, {"scene": scene}))
        analyses.append(out["analysis"])
        figs = {k: str(tmp_path / f"{scene}_{k}.png") for k in ("pdfs", "profile", "convergence")}
        _run("plot_scene.py", _sm({"ensemble": str(path), "analysis": out["analysis"],
                                   "convergence": out["convergence"]}, figs, tmp_path / f"{scene}_plot.log",
                                  {"analysis": cfg}, {"scene": scene}))
        for f in figs.values():
            assert Path(f).stat().st_size > 10_000
    app = {"json": str(tmp_path / "application.json"), "table": str(tmp_path / "application.csv")}
    _run("run_application.py", _sm({"ensemble": str(ensembles["case1"])}, app, tmp_path / "app.log", {"analysis": cfg}))
    tables = {k: str(tmp_path / f"{k}.csv") for k in ("components", "scenes", "rotation", "bp_points", "bp_regression")}
    _run("summarise.py", _sm({"scenes": analyses, "application": app["json"]},
                             {"summary": str(tmp_path / "summary.json"), **tables}, tmp_path / "sum.log",
                             {"analysis": cfg}))
    summary = json.loads((tmp_path / "summary.json").read_text())   # strict JSON: NaN written as null
    assert set(summary["scenes"]) == {"case1", "case2"}
    comp = summary["scenes"]["case2"]["points"]["A"]["components"]["11"]
    for key in ("expected", "interval", "sample_mean", "standard_error", "n", "fit", "families"):
        assert key in comp
    assert len(summary["application"]) == 3
    figs = {"bp": str(tmp_path / "bp.png"), "application": str(tmp_path / "app.png")}
    _run("plot_study.py", _sm({"summary": str(tmp_path / "summary.json")}, figs, tmp_path / "study.log"))
    for f in figs.values():
        assert Path(f).stat().st_size > 10_000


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
    np.savez(path, meta=np.array(json.dumps(meta)), id=np.arange(n, dtype=np.int64), x=np.array(xs), h=np.array(hs),
             r=np.full(n, r), stress=stress, n_contacts=np.full(n, 4, dtype=np.int32))
    png = tmp_path / "packing.png"
    _run("plot_packing.py", _sm({"run": str(path)}, {"png": str(png)}, tmp_path / "p.log",
                                {"measurement": {"points": {"O": [0.0, 0.1], "A": [0.08, 0.1]}, "mirror": True},
                                 "mean_diameter": 2 * r}, {"scene": "synthetic"}))
    assert png.stat().st_size > 10_000
