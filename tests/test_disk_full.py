"""A full disk at a writer (issue 45): a real file system that fills up (a small tmpfs, mounted by
the test as root), not a mock of the writer. For each writer: the write fails with an error that
names the file and says "disk full" with the errno, no file is left under the output's name nor a
temporary beside it, and once space is freed the same write completes (a run file bit-identical to
a clean run's). A writer that wrote in place would leave a partial file under the output's name."""

import json
import os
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
        pytest.skip(f"cannot mount a tmpfs here (root only): {mounted.stderr.decode()[-200:]}")

    def grow():
        subprocess.run(["mount", "-o", "remount,size=16m", str(folder)], check=True)

    try:
        yield folder, grow
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=False)


def yade(*args):
    return subprocess.run(YADE + [str(a) for a in args], capture_output=True, text=True, timeout=600)


def scene_file(tmp_path, cfg, name):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(dict(cfg, name=name)))
    return path


def assert_refused(proc, out):
    assert proc.returncode != 0
    assert os.listdir(out.parent) == [], "a partial file or a temporary is left on the full disk"
    assert f"disk full: {out} not written (No space left on device" in proc.stderr, proc.stderr[-3000:]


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
    from granular.io.outputs import write_json
    from granular.io.yade_modules import scene_module

    disk, grow = small_disk
    out = disk / "1.json"
    extract = {"meta": {"seed": 1}, "values": list(np.linspace(0, 1, 20_000))}  # ~400 KB of JSON
    with pytest.raises(scene_module("runfile").DiskFull, match=rf"disk full: {out} not written \(No space left"):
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

    from granular.io.vtk_files import write_polydata
    from granular.io.yade_modules import scene_module

    disk, grow = small_disk
    rng = np.random.default_rng(1)
    points = vtkPoints()
    points.SetData(numpy_to_vtk(rng.random((40_000, 3)), deep=True))  # ~1 MB, incompressible
    data = vtkPolyData()
    data.SetPoints(points)
    out = disk / "grains.vtp"
    with pytest.raises(scene_module("runfile").DiskFull, match=rf"disk full: {out} not written"):
        write_polydata(data, out, {"scene": "case1"})
    assert os.listdir(disk) == []
    grow()
    write_polydata(data, out, {"scene": "case1"})
    assert os.listdir(disk) == ["grains.vtp"]
