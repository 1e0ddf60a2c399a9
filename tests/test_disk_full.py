"""A full disk at a writer (one of the faults a cluster run meets): a real file system that fills up
(a small tmpfs, mounted by the test as root), not a mock of the writer. For each writer: the write
fails with an error that names the file and says "disk full" with the errno, no file is left under
the output's name nor a temporary beside it, and once space is freed the same write completes (a run
file bit-identical to a clean run's). A writer that wrote in place would leave a partial file under
the output's name."""

import errno
import json
import os
import resource
import signal
import subprocess

import numpy as np
import pytest

from fault_util import same_run
from scene_util import SCENE, YADE
from test_deposit_format import CASE2

CASE1 = {"n_particles": 300, "box_width": 0.3, "deposition": {"friction_deg": 30.0}}


@pytest.fixture
def small_disk(tmp_path):
    """(folder on a 64 KiB tmpfs, grow(): remount it at 16 MiB, space freed); unmounted at the end."""
    folder = tmp_path / "disk"
    folder.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)], capture_output=True)
    if mounted.returncode != 0:
        # ./test.sh runs as root (README): a full disk that cannot be made is a failure, not a skip
        pytest.fail(f"cannot mount a tmpfs (./test.sh runs as root): {mounted.stderr.decode()[-200:]}")

    def grow():
        subprocess.run(["mount", "-o", "remount,size=16m", str(folder)], check=True)

    try:
        yield folder, grow
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=False)


def fill(folder, leave=0):
    """Fill the file system of `folder` with folder/filler until a write fails for want of space,
    then free `leave` bytes of it: the next writer meets a disk with (about) `leave` bytes left."""
    filler = folder / "filler"
    with open(filler, "wb", buffering=0) as f:
        try:
            while True:
                f.write(b"\0" * 4096)
        except OSError as err:
            assert err.errno == errno.ENOSPC, err
    os.truncate(filler, max(0, filler.stat().st_size - leave))
    return filler


def yade(*args, fsize=None):
    """YADE on `args`; with `fsize`, under a file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored as a shell's
    `ulimit -f` leaves it for a batch job: a write past it fails with EFBIG)."""

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))

    return subprocess.run(
        YADE + [str(a) for a in args], capture_output=True, text=True, timeout=600, preexec_fn=limit if fsize else None
    )


def scene_file(tmp_path, cfg, name):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(dict(cfg, name=name)))
    return path


def assert_refused(proc, out, cause="No space left on device", left=()):
    assert proc.returncode != 0
    assert sorted(os.listdir(out.parent)) == sorted(left), "a partial file or a temporary is left beside the output"
    assert f"disk full: {out} not written ({cause}" in proc.stderr, proc.stderr[-3000:]


@pytest.mark.slow
def test_a_run_file_on_a_full_disk(tmp_path, small_disk):
    disk, grow = small_disk
    cfg = scene_file(tmp_path, CASE1, "case1")
    clean = tmp_path / "clean.npz"
    assert yade(SCENE, cfg, 1, clean).returncode == 0
    out = disk / "1.npz"
    assert_refused(yade(SCENE, cfg, 1, out), out)
    grow()
    assert yade(SCENE, cfg, 1, out).returncode == 0
    assert os.listdir(disk) == ["1.npz"] and same_run(out, clean)


@pytest.mark.slow
def test_a_run_file_over_a_file_size_limit(tmp_path):
    """EFBIG: a batch job's file-size limit (`ulimit -f`, RLIMIT_FSIZE) smaller than the run file."""
    cfg = scene_file(tmp_path, CASE1, "case1")
    clean, out = tmp_path / "clean.npz", tmp_path / "runs" / "1.npz"
    assert yade(SCENE, cfg, 1, clean).returncode == 0
    assert clean.stat().st_size > 16384
    out.parent.mkdir()
    assert_refused(yade(SCENE, cfg, 1, out, fsize=16384), out, cause="File too large")
    assert yade(SCENE, cfg, 1, out).returncode == 0
    assert os.listdir(out.parent) == ["1.npz"] and same_run(out, clean)


@pytest.mark.slow
def test_a_deposit_on_a_full_disk(tmp_path, small_disk):
    """O.save into a full disk hangs (YADE 2023.02a): the deposit is written by Python instead."""
    disk, grow = small_disk
    cfg = scene_file(tmp_path, CASE2, "case2")
    clean = tmp_path / "clean.yade.gz"
    assert yade(SCENE, "--deposit", cfg, 1, clean).returncode == 0
    out = disk / "1.yade.gz"
    assert_refused(yade(SCENE, "--deposit", cfg, 1, out), out)
    grow()
    assert yade(SCENE, "--deposit", cfg, 1, out).returncode == 0
    assert os.listdir(disk) == ["1.yade.gz"]
    for deposit, run in ((clean, tmp_path / "clean.npz"), (out, tmp_path / "redone.npz")):
        proc = yade(SCENE, "--from-deposit", deposit, cfg, 1, run)
        assert proc.returncode == 0, proc.stderr[-2000:]
    clean_meta, redone = np.load(tmp_path / "clean.npz"), np.load(tmp_path / "redone.npz")
    assert all(np.array_equal(clean_meta[k], redone[k]) for k in clean_meta.files if k != "meta")


def test_a_json_output_on_a_full_disk(small_disk):
    from granular.checkout import yade_module
    from granular.io.outputs import write_json

    disk, grow = small_disk
    out = disk / "1.json"
    extract = {"meta": {"seed": 1}, "values": list(np.linspace(0, 1, 20_000))}  # ~400 KB of JSON
    with pytest.raises(yade_module("runfile").DiskFull, match=rf"disk full: {out} not written \(No space left"):
        write_json(extract, out)
    assert os.listdir(disk) == []
    grow()
    write_json(extract, out)
    assert json.loads(out.read_text())["values"][-1] == 1.0 and os.listdir(disk) == ["1.json"]


def test_a_vtk_file_on_a_full_disk(small_disk):
    """VTK's writer reports no errno (Write() returns 0): the full file system is seen by atomic_path."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkPolyData

    from granular.checkout import yade_module
    from granular.io.vtk_files import write_polydata

    disk, grow = small_disk
    rng = np.random.default_rng(1)
    points = vtkPoints()
    points.SetData(numpy_to_vtk(rng.random((40_000, 3)), deep=True))  # ~1 MB, incompressible
    data = vtkPolyData()
    data.SetPoints(points)
    out = disk / "grains.vtp"
    with pytest.raises(yade_module("runfile").DiskFull, match=rf"disk full: {out} not written"):
        write_polydata(data, out, {"scene": "case1"})
    assert os.listdir(disk) == []
    grow()
    write_polydata(data, out, {"scene": "case1"})
    assert os.listdir(disk) == ["grains.vtp"]


def test_an_ensemble_on_a_full_disk(tmp_path, small_disk):
    """The gather's netCDF writer (netCDF4/HDF5) loses the errno: the full file system is seen by atomic_path."""
    from granular.io.ensemble_dataset import gather
    from granular.scene import control_points
    from test_extract import MEASUREMENT
    from test_gather import make_extracts

    disk, grow = small_disk
    paths = make_extracts(tmp_path, [1, 2, 3], failed=(2,))
    clean, out = tmp_path / "clean.nc", disk / "ensemble.nc"
    attrs = {"scene": "handmade", "case": 1}
    gather(paths, clean, control_points(MEASUREMENT), attrs)
    fill(disk, leave=4096)
    with pytest.raises(Exception) as refused:
        gather(paths, out, control_points(MEASUREMENT), attrs)
    assert os.listdir(disk) == ["filler"], "a partial ensemble.nc or a temporary is left"
    assert_disk_full(refused, out)
    grow()
    assert gather(paths, out, control_points(MEASUREMENT), attrs) == [{"seed": 2, "cause": "guard: NaN in deposition"}]
    assert sorted(os.listdir(disk)) == ["ensemble.nc", "filler"]
    assert_same_dataset(out, clean)


def test_grains_on_a_full_disk(tmp_path, small_disk):
    from granular.io import grain_dataset
    from granular.io.runfile import read_run
    from granular.physics.extraction import cell_areas
    from handmade import lattice_run, write_run

    disk, grow = small_disk
    paths = [write_run(tmp_path / f"{seed}.npz", lattice_run(rows=20, seed=seed)) for seed in (1, 2, 3)]
    clean, out = tmp_path / "clean.nc", disk / "grains.nc"

    def gather(path):
        return grain_dataset.gather_grains(paths, path, {"scene": "handmade"}, lambda r: cell_areas(r, 0.01), read_run)

    gather(clean)
    fill(disk, leave=4096)
    with pytest.raises(Exception) as refused:
        gather(out)
    assert os.listdir(disk) == ["filler"], "a partial grains.nc or a temporary is left"
    assert_disk_full(refused, out)
    grow()
    assert gather(out) == {"n_runs": 3, "n_grains": 600, "failed": []}
    assert sorted(os.listdir(disk)) == ["filler", "grains.nc"]
    assert_same_dataset(out, clean)


def assert_disk_full(refused, out):
    from granular.checkout import yade_module

    assert refused.type is yade_module("runfile").DiskFull, refused.value
    assert f"disk full: {out} not written (No space left on device" in str(refused.value)


def assert_same_dataset(path, reference):
    """The same variables, values and attributes (the creation time aside)."""
    import xarray as xr

    with xr.open_dataset(path) as got, xr.open_dataset(reference) as want:
        skip = {"history", "date_created"}
        assert {k: v for k, v in got.attrs.items() if k not in skip} == {
            k: v for k, v in want.attrs.items() if k not in skip
        }
        xr.testing.assert_identical(got.drop_attrs(), want.drop_attrs())
