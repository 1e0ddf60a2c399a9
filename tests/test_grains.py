"""grains.nc, every grain of every run (workflow/DATASET.md): the per-grain values of real smoke runs
equal the run file's bit for bit and every run's count is its N; V^m is the extraction's; a failed
run keeps its place with count 0; runs of another scene config are refused; the writer's memory
does not grow with the number of runs."""

import json
import subprocess
import sys
import textwrap

import netCDF4
import numpy as np
import pytest
import xarray as xr

from granular.io import grain_dataset
from granular.io.runfile import read_run, write_failed_run
from granular.physics.extraction import cell_areas
from handmade import lattice_run, write_run
from workflow_util import smoke_config


def same_bits(a, b):
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("scene", ["case1", "case2", "packing"])
def test_smoke_grains_equal_the_run_files_bit_for_bit(smoke_run, scene):
    workdir, _ = smoke_run
    cfg = smoke_config()["scenes"][scene]
    folder = workdir / "results" / "smoke" / scene
    ds = xr.open_dataset(folder / "grains.nc")
    ens = xr.open_dataset(folder / "ensemble.nc")
    assert list(ds["run"].values) == list(ens["run"].values)
    assert ds["count"].attrs["sample_dimension"] == "grain"
    assert ds.attrs["config_hash"] == ens.attrs["config_hash"] and ds.attrs["format"] == grain_dataset.FORMAT
    for name, units in (("x", "m"), ("h", "m"), ("r", "m"), ("cell_area", "m2"), ("stress", "J/m")):
        assert ds[name].attrs["units"] == units
        assert ds[name].encoding["zlib"] and ds[name].encoding["shuffle"]
    start = grain_dataset.offsets(ds["count"].values)
    assert start[-1] == ds.sizes["grain"] and list(ds["first_grain"].values) == list(start[:-1])
    for k, seed in enumerate(ds["run"].values):
        run = read_run(folder / "runs" / f"{seed}.npz")
        n = int(ds["count"][k])
        assert n == run.meta["n_particles"] == len(run.id) == cfg["simulation"]["n_particles"]
        sl = slice(start[k], start[k + 1])
        got = {v: ds[v].values[sl] for v in ("grain_id", "x", "h", "r", "n_contacts", "cell_area", "grain_seed")}
        # body ids are stored as CF-1.8's int32 (the writer refuses one that does not fit): the same
        # values, not the run file's int64 bits
        assert got["grain_id"].dtype == np.int32 and np.array_equal(got["grain_id"], run.id)
        assert same_bits(got["n_contacts"], run.n_contacts)
        for v in ("x", "h", "r"):
            assert same_bits(got[v], getattr(run, v)), v
        assert same_bits(ds["stress"].values[sl].reshape(n, 2, 2), run.stress)
        assert (got["grain_seed"] == seed).all()
        # V^m: the extraction's cells, and the cell of each control point is ensemble.nc's cell_area
        assert same_bits(got["cell_area"], cell_areas(run, cfg["simulation"]["mean_diameter"]))
        for point in ens["point"].values:
            grain = int(ens["cell_grain"].sel(run=seed, point=point))
            assert got["cell_area"][list(run.id).index(grain)] == float(ens["cell_area"].sel(run=seed, point=point))


def test_iter_runs_reads_every_run_in_blocks(smoke_run):
    workdir, _ = smoke_run
    path = workdir / "results" / "smoke" / "case1" / "grains.nc"
    whole = {seed: v for seed, v in grain_dataset.iter_runs(path)}
    small = {seed: v for seed, v in grain_dataset.iter_runs(path, max_grains=150)}  # fewer grains than one run
    assert list(whole) == list(small) == [1, 2, 3]
    for seed in whole:
        for name in ("x", "stress", "cell_area"):
            assert np.array_equal(whole[seed][name], small[seed][name])
        assert whole[seed]["stress"].shape == (200, 2, 2)


@pytest.mark.quick
def test_failed_run_keeps_its_place_with_count_zero(tmp_path):
    paths = [
        write_run(tmp_path / "1.npz", lattice_run(rows=8, seed=1)),
        tmp_path / "2.npz",
        write_run(tmp_path / "3.npz", lattice_run(rows=9, seed=3)),
    ]
    write_failed_run(paths[1], {"format_version": 2, "status": "failed", "seed": 2, "cause": "guard: NaN"})
    out = grain_dataset.gather_grains(
        paths, tmp_path / "grains.nc", {"scene": "handmade"}, lambda run: cell_areas(run, 0.01), read_run
    )
    assert out == {"n_runs": 3, "n_grains": 80 + 90, "failed": [2]}
    ds = xr.open_dataset(tmp_path / "grains.nc")
    assert list(ds["count"].values) == [80, 0, 90] and list(ds["status"].values) == ["ok", "failed", "ok"]
    assert json.loads(ds.attrs["failed_seeds"]) == [2] and ds.attrs["box_x_min"] == -0.05
    assert [s for s, _ in grain_dataset.iter_runs(tmp_path / "grains.nc")] == [1, 3]
    third = read_run(paths[2])
    assert same_bits(ds["x"].values[80:], third.x)
    # the lattice's cells are D × D squares: V^m = D²
    assert np.allclose(ds["cell_area"].values, 1e-4)


@pytest.mark.quick
def test_runs_of_another_scene_config_are_refused(tmp_path):
    other = lattice_run(seed=2)
    meta = json.loads(str(other["meta"]))
    meta["config_hash"] = "another"
    other["meta"] = np.array(json.dumps(meta))
    paths = [write_run(tmp_path / "1.npz", lattice_run(seed=1)), write_run(tmp_path / "2.npz", other)]
    with pytest.raises(ValueError, match="2 different scene configs"):
        grain_dataset.gather_grains(paths, tmp_path / "grains.nc", {}, lambda run: cell_areas(run, 0.01), read_run)


WRITER = textwrap.dedent("""
    import sys
    from types import SimpleNamespace
    import numpy as np
    from granular.io.grain_dataset import GrainsWriter

    def rss_mb():
        for line in open("/proc/self/status"):
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024

    n, rng = 5000, np.random.default_rng(0)
    writer = GrainsWriter({path!r}, {{}})
    marks = {{}}
    for seed in range(1, {runs} + 1):
        run = SimpleNamespace(ok=True, meta={{"seed": seed, "box": {{"x_min": -0.5, "x_max": 0.5, "floor_h": 0.0}}}},
                              id=np.arange(n), x=rng.uniform(-0.5, 0.5, n), h=rng.uniform(0, 0.5, n),
                              r=np.full(n, 0.005), stress=rng.exponential(1.0, (n, 2, 2)),
                              n_contacts=np.full(n, 4, np.int32))
        writer.add(run, rng.uniform(5e-5, 1.5e-4, n))
        if seed in (150, {runs}):
            marks[seed] = rss_mb()
    writer.close()
    print(marks[150], marks[{runs}])
""")


def test_writer_memory_does_not_grow_with_the_runs(tmp_path):
    """400 runs of 5000 grains (≈ 170 MB of values): the writer's resident memory after run 400 is
    within a few MB of that after run 150 (by then the 4 MiB chunk caches are full; with netCDF's
    default 64 MiB each it grew by 140 MB over these runs) and stays far below the data written."""
    code = WRITER.format(path=str(tmp_path / "g.nc"), runs=400)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    at_150, at_400 = map(float, out.split())
    assert at_400 - at_150 < 8 and at_400 < 150, (at_150, at_400)
    with netCDF4.Dataset(tmp_path / "g.nc") as nc:
        assert nc.dimensions["grain"].size == 400 * 5000


def test_smoke_correlation_and_the_study_tables(smoke_run):
    """The workflow made every scene's correlation.json and the study's independence tables; the
    packing scene's band is exactly its packing sample (ensemble.nc's sample grains)."""
    import pandas as pd

    workdir, _ = smoke_run
    results = workdir / "results" / "smoke"
    for scene in ("case1", "case2", "packing"):
        res = json.loads((results / scene / "correlation.json").read_text())
        assert [b["h"] for b in res["bands"]] == sorted(
            {xy[1] for xy in smoke_config()["scenes"][scene]["measurement"]["points"].values()}
        )
        assert res["bands"][0]["correlation"]["n_grains"] > 0
    res = json.loads((results / "packing" / "correlation.json").read_text())
    ens = xr.open_dataset(results / "packing" / "ensemble.nc")
    band = res["bands"][0]
    assert band["packing_sample"] and band["correlation"]["n_grains"] == ens.sizes["sample"]
    tables = {
        name: pd.read_csv(results / "tables" / f"{name}.csv")
        for name in ("correlation", "normal_shear", "frame", "packing_sample")
    }
    assert set(tables["correlation"]["scene"]) == {"case1", "case2", "packing"}
    assert {"length_D", "integral_scale_D", "n_eff_100", "white_noise_pvalue"} <= set(tables["correlation"])
    assert {"cv95_erlang", "cv95_independent", "cv95_windows", "cv95_predicted"} <= set(tables["frame"])
    assert {"11-13", "zz-xz"} <= set(tables["normal_shear"]["pair"])
    assert set(tables["packing_sample"]["component"]) == {"zz", "xx", "xz"}
    for name in ("correlation", "frame"):
        assert (results / "figures" / f"{name}.png").stat().st_size > 10_000
