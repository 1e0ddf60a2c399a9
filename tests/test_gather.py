"""Gather: extracts → ensemble.nc with the documented dims, variables, units and provenance;
failed runs are kept and flagged; a corrupt extract stops the gather with its file name."""

import json

import numpy as np
import pytest
import xarray as xr

from granular.io.ensemble_dataset import gather, refuse_mixed_config_hashes
from granular.io.runfile import read_run
from granular.physics.extraction import extract_run
from granular.scene import control_points
from handmade import lattice_run, write_run
from test_extract import MEASUREMENT, SIMULATION


def make_extracts(tmp_path, seeds, failed=()):
    paths = []
    for seed in seeds:
        if seed in failed:
            extract = {"seed": seed, "status": "failed", "cause": "guard: NaN in deposition", "meta": {}}
        else:
            run = read_run(write_run(tmp_path / f"{seed}.npz", lattice_run(rows=12 + seed, seed=seed)))
            extract = extract_run(run, MEASUREMENT, SIMULATION)
        path = tmp_path / f"{seed}.json"
        path.write_text(json.dumps(extract))
        paths.append(path)
    return paths


@pytest.mark.quick
def test_ensemble_has_documented_layout_and_values(tmp_path):
    paths = make_extracts(tmp_path, [1, 2, 3], failed=(2,))
    out = tmp_path / "ensemble.nc"
    failed = gather(paths, out, control_points(MEASUREMENT), {"scene": "handmade", "case": 1})
    assert failed == [{"seed": 2, "cause": "guard: NaN in deposition"}]
    ds = xr.open_dataset(out)
    assert dict(ds.sizes)["run"] == 3 and list(ds["point"].values) == ["O", "A", "A_m"]
    assert list(ds["component"].values) == ["xx", "xz", "zx", "zz"]
    assert ds["extensive_stress"].dims == ("run", "point", "component")
    assert ds["extensive_stress"].attrs["units"] == "J/m"
    assert list(ds["status"].values) == ["ok", "failed", "ok"]
    assert np.isnan(ds["extensive_stress"][1]).all()
    assert ds.attrs["n_failed"] == 1 and json.loads(ds.attrs["failed_seeds"]) == [2]
    assert ds.attrs["yade_version"] == "none"
    # values agree with the extract they came from
    third = json.loads(paths[2].read_text())
    assert np.allclose(ds["extensive_stress"].sel(point="A")[2], np.ravel(third["points"]["A"]["extensive_stress"]))
    assert float(ds["H"][2]) == pytest.approx(third["fit"]["H"])
    # profiles of different heights share the bin dimension, shorter ones padded with NaN
    assert ds.sizes["bin"] == len(third["profile"]["h"])
    assert np.isnan(ds["profile_sigma_zz"][0, -1])


@pytest.mark.quick
def test_corrupt_extract_is_named(tmp_path):
    paths = make_extracts(tmp_path, [1, 2])
    paths[1].write_text('{"seed": 2, "status": "ok", "me')
    with pytest.raises(ValueError, match="2.json"):
        gather(paths, tmp_path / "ensemble.nc", control_points(MEASUREMENT), {})


@pytest.mark.quick
def test_extracts_of_different_scene_configs_are_refused_and_named(tmp_path):
    paths = make_extracts(tmp_path, [1, 2, 3, 4], failed=(4,))  # a failed run carries no hash
    other = json.loads(paths[1].read_text())
    other["meta"]["config_hash"] = "another"
    paths[1].write_text(json.dumps(other))
    with pytest.raises(ValueError, match="2 different scene configs") as refused:
        gather(paths, tmp_path / "ensemble.nc", control_points(MEASUREMENT), {})
    message = str(refused.value)
    assert f"config_hash another: 1 run(s): {paths[1]}" in message
    assert f"config_hash 0: 2 run(s): {paths[0]} {paths[2]}" in message
    assert str(paths[3]) not in message
    # one scene config (and runs without a hash) passes; long lists are cut
    refuse_mixed_config_hashes({"1.json": "0", "2.json": "0", "3.json": None})
    with pytest.raises(
        ValueError,
        match=r"30 run\(s\): 0.json 1.json 2.json 3.json 4.json 5.json 6.json 7.json "
        r"8.json 9.json and 20 more",
    ):
        refuse_mixed_config_hashes({**{f"{i}.json": "a" for i in range(30)}, "x.json": "b"})


@pytest.mark.quick
def test_band_without_grains_is_nan_not_zero(tmp_path):
    # lattice rows sit at h = 0.005, 0.015, ...: with 5 mm bands every even band holds no centre
    measurement = dict(MEASUREMENT, profile=dict(MEASUREMENT["profile"], bin_height=0.005))
    run = read_run(write_run(tmp_path / "1.npz", lattice_run()))
    extract = extract_run(run, measurement, SIMULATION)
    szz = extract["profile"]["sigma_zz"]
    assert szz[0] is None and szz[2] is None and szz[1] is not None and szz[1] > 0
    path = tmp_path / "1.json"
    path.write_text(json.dumps(extract, allow_nan=False))  # strict JSON: null, not NaN
    gather([path], tmp_path / "ensemble.nc", control_points(measurement), {"scene": "handmade", "case": 1})
    prof = xr.open_dataset(tmp_path / "ensemble.nc")["profile_sigma_zz"].values[0]
    assert np.isnan(prof[0]) and np.isnan(prof[2]) and prof[1] == pytest.approx(szz[1])


def test_datasets_record_the_workflow_version_and_commit(tmp_path):
    """The version is the one the citation file declares; the commit is git's own answer for the
    checkout the code runs from (and "unknown" outside one)."""
    import subprocess
    from pathlib import Path

    import yaml

    from granular.io.ensemble_dataset import scene_attrs
    from granular.version import source_commit

    root = Path(__file__).resolve().parents[1]
    attrs = scene_attrs("f", "study", "scene", 1, dict(SIMULATION), MEASUREMENT)
    assert attrs["workflow_version"] == str(yaml.safe_load((root / "CITATION.cff").read_text())["version"])
    git = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True)
    if git.returncode == 0:
        assert attrs["workflow_commit"].removesuffix("-dirty") == git.stdout.strip()
    assert source_commit(tmp_path) == "unknown"
    paths = make_extracts(tmp_path, [1, 2])
    gather(paths, tmp_path / "e.nc", control_points(MEASUREMENT), attrs)
    with xr.open_dataset(tmp_path / "e.nc") as ds:
        assert ds.attrs["workflow_version"] == attrs["workflow_version"]
        assert ds.attrs["workflow_commit"] == attrs["workflow_commit"]


@pytest.mark.quick
def test_the_dataset_lists_the_machine_of_every_run(tmp_path):
    """Runs compare bit for bit only on one machine: the dataset says which seeds ran where (from
    each run file's meta.machine, carried by its extract)."""
    paths = make_extracts(tmp_path, [1, 2, 3])
    here, there = {"cpu": "one", "libc": "glibc 2.36"}, {"cpu": "another", "libc": "glibc 2.36"}
    for path, machine in zip(paths, (here, there, here), strict=True):
        extract = json.loads(path.read_text())
        extract["meta"]["machine"] = machine
        path.write_text(json.dumps(extract))
    out = tmp_path / "ensemble.nc"
    gather(paths, out, control_points(MEASUREMENT), {"scene": "handmade", "case": 1})
    with xr.open_dataset(out) as ds:
        machines = json.loads(ds.attrs["machines"])
    assert machines == [{"machine": here, "seeds": [1, 3]}, {"machine": there, "seeds": [2]}]
