"""The workflow end to end on config/smoke.yaml: datasets with the documented layout and values that
agree with the run files; a rerun does nothing; more seeds run only the new seeds."""

import json

import numpy as np
import pytest
import xarray as xr

from granular.io.runfile import read_run
from granular.physics.extraction import extract_run
from granular.scene import control_points
from workflow_util import job_counts, smoke_config, snakemake, write_config

PER_RUN = (
    "status",
    "dt",
    "iterations",
    "wall_time",
    "cpu_time",
    "converged",
    "H",
    "porosity",
    "K0",
    "footing_force",
    "extensive_stress",
    "cell_area",
    "profile_sigma_zz",
)


@pytest.mark.parametrize("scene", ["case1", "case2", "packing"])
def test_every_scene_has_a_documented_dataset(smoke_run, scene):
    workdir, _ = smoke_run
    config = smoke_config()["scenes"][scene]
    ds = xr.open_dataset(workdir / "results" / "smoke" / scene / "ensemble.nc")
    assert ds.sizes["run"] == config["seeds"]["count"]
    assert list(ds["run"].values) == list(range(1, 1 + config["seeds"]["count"]))
    for name in PER_RUN:
        assert name in ds, name
        assert ds[name].dims[0] == "run"
    assert ds["extensive_stress"].attrs["units"] == "J/m" and ds["H"].attrs["units"] == "m"
    for attr in ("config_hash", "yade_version", "packages", "created", "control_volume", "case"):
        assert attr in ds.attrs, attr
    assert ds.attrs["yade_version"].startswith("2023")
    assert set(ds["status"].values) == {"ok"}
    assert (ds["force_balance_error"] < 0.01).all()
    expected_points = [p[0] for p in control_points(config["measurement"])]
    assert list(ds["point"].values) == expected_points
    if scene == "case2":
        assert np.isfinite(ds["footing_force"]).all()
        target = config["simulation"]["loading"]["footing_width"] * config["simulation"]["loading"]["surface_load"]
        assert np.allclose(ds["footing_force"], target, rtol=0.02)
    else:
        assert np.isnan(ds["footing_force"]).all()
    if scene == "packing":
        assert ds.sizes["sample"] > 10
        band = config["measurement"]["packing_sample"]
        h_o = config["measurement"]["points"]["O"][1]
        assert (abs(ds["sample_h"] - h_o) <= band["band_half_height"]).all()


def test_dataset_values_agree_with_the_run_files(smoke_run):
    workdir, _ = smoke_run
    scene = smoke_config()["scenes"]["case2"]
    ds = xr.open_dataset(workdir / "results" / "smoke" / "case2" / "ensemble.nc")
    for seed in ds["run"].values:
        run = read_run(workdir / "results" / "smoke" / "case2" / "runs" / f"{seed}.npz")
        fresh = extract_run(run, scene["measurement"], scene["simulation"])
        row = ds.sel(run=seed)
        assert float(row["dt"]) == run.meta["dt"]
        assert float(row["footing_force"]) == run.meta["footing"]["force"][1]
        for point, values in fresh["points"].items():
            assert np.allclose(
                row["extensive_stress"].sel(point=point), np.ravel(values["extensive_stress"]), rtol=1e-12, atol=0
            )
            grain = int(row["cell_grain"].sel(point=point))
            i = int(np.flatnonzero(run.id == grain)[0])
            # Σ^c = Σ^m / V^m · V^c of that grain's own run-file row
            sigma_c = run.stress[i] / float(row["cell_area"].sel(point=point)) * ds.attrs["control_volume"]
            assert np.allclose(row["extensive_stress"].sel(point=point), sigma_c.ravel(), rtol=1e-12)


def test_rerun_does_nothing_and_more_seeds_run_only_the_new_ones(smoke_run):
    workdir, configfile = smoke_run
    again = snakemake(workdir, "-n", configfile=configfile)
    assert job_counts(again.stdout) == {}, again.stdout[-2000:]
    assert "Nothing to be done" in again.stdout + again.stderr

    config = json.loads(json.dumps(smoke_config()))
    config["scenes"]["case1"]["seeds"]["count"] += 1
    more = write_config(workdir / "more.yaml", config)
    runs = workdir / "results" / "smoke" / "case1" / "runs"
    before = {p.name: p.stat().st_mtime_ns for p in runs.glob("*.npz")}
    counts = job_counts(snakemake(workdir, "-n", configfile=more).stdout)
    assert counts.get("simulate") == 1 and counts.get("extract") == 1, counts
    snakemake(workdir, "results/smoke/case1/ensemble.nc", configfile=more)
    after = {p.name: p.stat().st_mtime_ns for p in runs.glob("*.npz")}
    assert set(after) == set(before) | {"4.npz"}
    assert all(after[name] == before[name] for name in before)
