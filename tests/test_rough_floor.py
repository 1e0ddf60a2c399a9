"""The rough floor (yade/box_floor.py, schema key `floor`): a seeded row of fixed disks on the wall,
boundary bodies whose forces are the floor's. Real YADE runs of tiny scenes; every check is against
the schema's description of the row, the contact arrays or equilibrium, not the builder's code."""

import json
import math
import subprocess

import numpy as np
import pytest

from granular.io.runfile import read_run
from granular.io.vtk_files import boundaries_polydata
from scene_util import SCENE, YADE, have_yade, load, run_scene, small_simulation

pytestmark = pytest.mark.skipif(not have_yade(), reason="needs yade")

D, RHO, G = 0.01, 2600.0, 9.81
ROUGH = {"kind": "rough"}  # the schema's defaults: diameters 0.5-1.0 D, gaps <= 0.3 D, lifts <= 0.3 D
# the small scenes, 20 D wide, on the rough floor; Case 2's footing held at 2a·p after its first reach
CASE1 = small_simulation("small_case1", {"box_width": 0.2, "floor": ROUGH})
CASE2 = small_simulation(
    "small_case2", {"floor": ROUGH, "loading": {"approach": "until_force", "after_first_reach": "hold"}}
)


@pytest.fixture(scope="module")
def rough(tmp_path_factory):
    root = tmp_path_factory.mktemp("rough")
    out = {}
    for tag, seed in (("a", 1), ("b", 2)):
        proc, path = run_scene(CASE1, seed, root / tag, "rough")
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
        out[tag] = path
    return out


def test_the_row_is_the_one_the_schema_describes(rough):
    _, meta = load(rough["a"])
    floor = meta["floor"]
    x, h, r = (np.array(floor[k]) for k in ("x", "h", "r"))
    half = CASE1["box_width"] / 2
    assert floor["kind"] == "rough" and len(floor["id"]) == len(x) > 10
    assert np.all((2 * r >= 0.5 * D - 1e-12) & (2 * r <= 1.0 * D + 1e-12))
    gaps = np.diff(x) - r[1:] - r[:-1]
    assert np.all(gaps >= -1e-12) and np.all(gaps <= 0.3 * D + 1e-12)  # no overlaps, none a grain falls through
    assert 0 <= x[0] - r[0] + half <= 0.3 * D + 1e-12
    assert x[-1] + r[-1] <= half and half - (x[-1] + r[-1]) <= 1.3 * D  # the next disk would not fit
    assert np.all((h - r >= -1e-12) & (h - r <= 0.3 * D + 1e-12))
    assert not set(floor["id"]) & set(meta["boundary_ids"].values())


def test_its_disks_are_boundary_and_their_forces_the_floors(rough):
    run = read_run(rough["a"])
    meta, c = run.meta, run.contacts
    floor_ids = [meta["boundary_ids"]["floor"]] + meta["floor"]["id"]
    assert not np.isin(floor_ids, run.id).any()  # not grains
    touching = np.isin(c.id, meta["floor"]["id"]).any(axis=1)
    assert touching.sum() >= len(meta["floor"]["id"]) // 2  # the packing rests on the disks
    carried = sum(c.on_body(i) for i in floor_ids)
    assert np.allclose(carried, meta["reactions"]["floor"], rtol=1e-10, atol=1e-9)
    weight = meta["total_weight"]
    fz = sum(f[1] for f in meta["reactions"].values())
    assert abs(-fz / weight - 1) < 0.01  # the floor row and the walls carry the weight
    # Σ_m Σ^m = Σ_boundaries Σ_c x^c ⊗ F^c + Σ_m x^m ⊗ (0, m g): the disks' moments are in the floor's
    mass = RHO * math.pi * run.r**2
    body = np.einsum("mi,mj->ij", np.c_[run.x, run.h], np.c_[0 * mass, mass * G])
    boundary = sum(np.array(m) for m in meta["boundary_moments"].values())
    total = run.stress.sum(axis=0)
    assert np.abs(total - (boundary + body)).max() < 0.01 * np.abs(total).max()


def test_the_row_is_seeded(rough):
    a, b = load(rough["a"])[1]["floor"], load(rough["b"])[1]["floor"]
    assert a["x"] != b["x"]
    cfg = json.loads((rough["a"].parent / "rough.json").read_text())
    proc, again = run_scene({k: v for k, v in cfg.items() if k != "name"}, 1, rough["a"].parent / "again", "rough")
    assert proc.returncode == 0
    assert load(again)[1]["floor"] == a


def test_the_vtk_boundaries_draw_every_disk(rough):
    meta = load(rough["a"])[1]
    poly = boundaries_polydata(meta["box"], meta["boundary_ids"], 0.2, None, meta["floor"])
    assert poly.GetNumberOfLines() == 3 + len(meta["floor"]["id"])
    ids = [poly.GetCellData().GetArray("boundary_id").GetValue(k) for k in range(poly.GetNumberOfCells())]
    assert ids[3:] == meta["floor"]["id"]


def test_a_start_inside_the_row_is_refused_naming_the_key(tmp_path):
    proc, out = run_scene(dict(CASE1, floor={"kind": "rough", "start_lift": 0.5}), 1, tmp_path, "bad")
    assert proc.returncode == 2 and not out.exists()
    assert "floor.start_lift" in proc.stderr


def test_a_deposit_keeps_the_row_for_its_footing(tmp_path):
    cfg_path = tmp_path / "case2.json"
    cfg_path.write_text(json.dumps(dict(CASE2, name="case2")))
    deposit, run = tmp_path / "1.yade.gz", tmp_path / "1.npz"
    for args in (
        ["--deposit", str(cfg_path), "1", str(deposit)],
        ["--from-deposit", str(deposit), str(cfg_path), "1", str(run)],
    ):
        proc = subprocess.run(YADE + [str(SCENE), *args], capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    loaded = read_run(run)
    meta = loaded.meta
    assert len(meta["floor"]["id"]) > 10
    # the footing's wave clock watched the whole floor: the load's arrival was seen through the disks
    assert meta["footing"]["wave"]["crossing_time"] > 0
    c = loaded.contacts
    carried = sum(c.on_body(i) for i in [meta["boundary_ids"]["floor"]] + meta["floor"]["id"])
    assert np.allclose(carried, meta["reactions"]["floor"], rtol=1e-10, atol=1e-9)
    pre = loaded.preload.contacts
    assert np.isin(pre.id, meta["floor"]["id"]).any()  # the pre-load packing rests on the same row
