"""Extraction on hand-made packings: cells tile the clipped domain, the control region is the cell
that holds the point, the gravity regression recovers a known profile, bad run files are named."""

import json

import numpy as np
import pytest

from granular.io.runfile import RunFileError, read_run
from granular.physics import cells
from granular.physics.extraction import extract_run
from granular.scene import control_points
from handmade import lattice_run, write_run

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

MEASUREMENT = {
    "control_volume": 2.5e-5,
    "points": {"O": [0.0, 0.04], "A": [0.021, 0.052]},
    "mirror": True,
    "profile": {"bin_height": 0.01, "wall_clearance": 0.0, "floor_clearance": 0.0, "surface_clearance": 0.0},
}
SIMULATION = {"mean_diameter": 0.01, "density": 2600.0, "gravity": 9.81, "box_width": 0.1}
BOX = {"x_min": -0.05, "x_max": 0.05, "floor_h": 0.0}


def test_cells_of_a_lattice_tile_the_box_and_interior_cells_are_squares(tmp_path):
    run = read_run(write_run(tmp_path / "1.npz", lattice_run()))
    zs, domain, area = cells.packing_cells(run.x, run.h, run.r, BOX, column_width=0.01)
    assert np.allclose(zs, 0.08)  # flat top at rows · D
    assert area.sum() == pytest.approx(domain.area, rel=1e-12)
    assert domain.area == pytest.approx(0.1 * 0.08, rel=1e-12)
    assert np.allclose(area, 1e-4, rtol=1e-9)  # every cell is a D × D square here


def test_interior_cells_of_a_hexagonal_packing_are_regular_hexagons():
    """Equal disks of diameter d on a triangular lattice (rows √3/2 d apart, every other row shifted
    by d/2): a cell away from the walls, the floor and the surface is the regular hexagon of area
    √3/2 d² (no square symmetry to hide a wrong bisector); the cells still tile the domain."""
    d, columns, rows = 0.01, 10, 9
    width = columns * d
    x, h = [], []
    for k in range(rows):
        shift = 0.25 * d if k % 2 == 0 else 0.75 * d
        for i in range(columns - (k % 2)):
            x.append(-width / 2 + shift + i * d)
            h.append(d / 2 + k * np.sqrt(3) / 2 * d)
    x, h = np.array(x), np.array(h)
    r = np.full(len(x), d / 2)
    box = {"x_min": -width / 2, "x_max": width / 2, "floor_h": 0.0}
    _, domain, area = cells.packing_cells(x, h, r, box, column_width=d)
    assert area.sum() == pytest.approx(domain.area, rel=1e-12)
    interior = (np.abs(x) < width / 2 - 1.5 * d) & (h > d) & (h < h.max() - d)
    assert interior.sum() >= 20
    assert np.allclose(area[interior], np.sqrt(3) / 2 * d**2, rtol=1e-9)
    assert not np.allclose(area[~interior], np.sqrt(3) / 2 * d**2, rtol=1e-3)  # the edges are not


def test_cells_of_an_irregular_polydisperse_packing_are_the_rectangles_worked_out_by_hand():
    """Disks of different radii on a grid of unequal spacings: each Voronoi cell of the centres is the
    rectangle between the midpoints to its neighbours (the wall, the floor, the flat free surface at
    the top disks' tops for the outer ones), its area worked out here without Voronoi. V^m is the
    cell of the centres, whatever the radii."""
    xs = np.array([-0.045, -0.033, -0.02, -0.004, 0.01, 0.022, 0.04])  # box −0.05 … 0.05
    hs = np.array([0.006, 0.017, 0.03, 0.041])
    rng = np.random.default_rng(5)
    X, Hh = np.meshgrid(xs, hs)
    x, h = X.ravel(), Hh.ravel()
    r = rng.uniform(0.003, 0.005, len(x))
    r[h == hs[-1]] = 0.004  # the top disks' tops: a flat surface at 0.045 m
    walls = np.concatenate([[-0.05], (xs[1:] + xs[:-1]) / 2, [0.05]])
    levels = np.concatenate([[0.0], (hs[1:] + hs[:-1]) / 2, [hs[-1] + 0.004]])
    width = dict(zip(xs, np.diff(walls), strict=True))
    height = dict(zip(hs, np.diff(levels), strict=True))
    by_hand = np.array([width[a] * height[b] for a, b in zip(x, h, strict=True)])
    _, domain, area = cells.packing_cells(x, h, r, BOX, column_width=0.01)
    assert domain.area == pytest.approx(0.1 * 0.045, rel=1e-12)
    assert np.allclose(area, by_hand, rtol=1e-9, atol=0)
    assert len(set(np.round(by_hand, 12))) > 10  # the cells differ from one another


def test_cells_clip_to_an_uneven_free_surface(tmp_path):
    arrays = lattice_run()
    keep = ~((arrays["h"] > 0.07) & (arrays["x"] > 0.0))  # remove the top row on the right half
    for key in ("id", "x", "h", "r", "stress", "n_contacts"):
        arrays[key] = arrays[key][keep]
    run = read_run(write_run(tmp_path / "1.npz", arrays))
    _, domain, area = cells.packing_cells(run.x, run.h, run.r, BOX, column_width=0.01)
    assert area.sum() == pytest.approx(domain.area, rel=1e-12)
    assert 0.1 * 0.07 < domain.area < 0.1 * 0.08


def test_control_region_is_the_cell_that_contains_the_point(tmp_path):
    run = read_run(write_run(tmp_path / "1.npz", lattice_run()))
    out = extract_run(run, MEASUREMENT, SIMULATION)
    # O = (0, 0.04) lies on a cell corner; A = (0.021, 0.052) inside the cell centred (0.025, 0.055)
    a = out["points"]["A"]
    i = a["grain"]
    assert (run.x[i], run.h[i]) == pytest.approx((0.025, 0.055))
    assert abs(run.x[i] - 0.021) <= 0.005 and abs(run.h[i] - 0.052) <= 0.005
    mirror = out["points"]["A_m"]
    assert run.x[mirror["grain"]] == pytest.approx(-0.025) and mirror["mirror_sign"] == -1
    assert a["cell_area"] == pytest.approx(1e-4)
    # Σ^c = σ^m V^c with σ^m = Σ^m / V^m
    expected = run.stress[i] / 1e-4 * 2.5e-5
    assert np.allclose(a["extensive_stress"], expected)
    assert [p[0] for p in control_points(MEASUREMENT)] == ["O", "A", "A_m"]  # O sits on x = 0: no mirror


def test_gravity_regression_recovers_the_lattice_profile(tmp_path):
    run = read_run(write_run(tmp_path / "1.npz", lattice_run(rows=20)))
    fit = extract_run(run, MEASUREMENT, SIMULATION)["fit"]
    # lattice_run sets Σ_zz = (H − h) D² on D² cells: σ_zz = 1 Pa/m · (H − h), H = 0.2 m
    assert fit["gamma"] == pytest.approx(1.0, rel=1e-9)
    assert fit["H"] == pytest.approx(0.2, rel=1e-9)
    assert fit["K0"] == pytest.approx(0.5, rel=1e-9)
    assert fit["r2"] == pytest.approx(1.0)


def test_truncated_run_file_is_named_in_the_error(tmp_path):
    path = write_run(tmp_path / "7.npz", lattice_run())
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(RunFileError, match="7.npz"):
        read_run(path)


def test_run_file_with_nan_is_rejected(tmp_path):
    arrays = lattice_run()
    arrays["stress"][3, 0, 0] = np.nan
    with pytest.raises(RunFileError, match="NaN"):
        read_run(write_run(tmp_path / "3.npz", arrays))


def test_wrong_format_version_is_rejected(tmp_path):
    arrays = lattice_run()
    meta = json.loads(str(arrays["meta"]))
    meta["format_version"] = 99
    arrays["meta"] = np.array(json.dumps(meta))
    with pytest.raises(RunFileError, match="format_version"):
        read_run(write_run(tmp_path / "4.npz", arrays))
