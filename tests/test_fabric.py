"""K₀ from the contacts (src/granular/physics/fabric.py): on a hand-made triangular lattice with known
forces the decomposition returns them and the lattice's closed form; on a real YADE packing (flat
and rough floor) its parts add up to the gravity fit's K₀ exactly."""

import numpy as np
import pytest

from granular.io.ensemble_dataset import FABRIC_VARIABLES
from granular.io.runfile import Contacts, Run, read_run
from granular.physics import fabric
from granular.physics.extraction import extract_run
from scene_util import have_yade, run_scene

R = 0.005
SQ3 = np.sqrt(3.0)


def lattice(rows=12, cols=16, horizontal=3.0, inclined=2.0):
    """Disks of radius R touching on a triangular lattice with horizontal rows; every contact
    compressed by `horizontal` (0°) or `inclined` (±60°) N/m, normal forces only, contact points at
    the midpoints. Σ^m by its definition, contact by contact."""
    grid = {(row, c): k for k, (row, c) in enumerate((row, c) for row in range(rows) for c in range(cols))}
    x = np.array([(2 * c + (row % 2)) * R for row, c in grid])
    h = np.array([R + row * SQ3 * R for row, c in grid])
    pairs, forces = [], []
    for (row, c), k in grid.items():
        right = grid.get((row, c + 1))
        up = [grid.get((row + 1, c + (row % 2) - 1)), grid.get((row + 1, c + (row % 2)))]
        for other, f in [(right, horizontal)] + [(u, inclined) for u in up]:
            if other is not None:
                pairs.append((k, other))
                forces.append(f)
    pairs, forces = np.array(pairs), np.array(forces)
    centres = np.column_stack([x, h])
    d = centres[pairs[:, 1]] - centres[pairs[:, 0]]
    n = d / np.linalg.norm(d, axis=1)[:, None]
    point = centres[pairs[:, 0]] + R * n
    normal = forces[:, None] * n  # on id2 by id1: pushed away from id1 (compression)
    stress = np.zeros((len(x), 2, 2))
    for (i, j), p, f in zip(pairs, point, normal, strict=True):
        stress[j] -= np.outer(p - centres[j], f)
        stress[i] -= np.outer(p - centres[i], -f)
    ids = np.arange(len(x)) + 100
    contacts = Contacts(ids[pairs], point, normal, np.zeros_like(normal))
    n_contacts = np.bincount(pairs.ravel(), minlength=len(x))
    run = Run(meta={}, id=ids, x=x, h=h, r=np.full(len(x), R), stress=stress, n_contacts=n_contacts, contacts=contacts)
    return run, rows, cols


def interior_bands(run, rows, cols):
    """The lattice's interior as the fit's input: away from the side columns, bands of one row each
    (bin height √3 R, rows at the band centres), the first and last rows left out."""
    away = (run.x > 1.5 * R) & (run.x < (2 * cols - 2.5) * R)
    bin_height = SQ3 * R
    n_bands = int(np.ceil((run.h.max() + R) / bin_height))
    fit_band = np.zeros(n_bands, bool)
    fit_band[1 : rows - 1] = True
    return away, bin_height, fit_band


@pytest.mark.quick
def test_a_triangular_lattice_gives_back_its_forces_and_the_closed_form():
    H, F = 3.0, 2.0
    run, rows, cols = lattice(horizontal=H, inclined=F)
    bands = interior_bands(run, rows, cols)
    k, use = fabric.band_grains(run.h, *bands)
    # the closed form per interior grain, from the definition: Σ_xx = R(2H + F), Σ_zz = 3RF
    assert np.allclose(run.stress[use, 0, 0], R * (2 * H + F)) and np.allclose(run.stress[use, 1, 1], 3 * R * F)
    area = np.full(len(run.x), 2 * SQ3 * R**2)  # the lattice's cell
    out = fabric.decomposition(run, area, bands)
    assert out["K0_contacts"] == pytest.approx((2 * H + F) / (3 * F), rel=1e-12)
    assert out["K0_horizontal"] == pytest.approx(2 * H / (3 * F), rel=1e-12)
    assert out["K0_diagonal"] == pytest.approx(1 / 3, rel=1e-12)
    assert out["K0_rest"] == pytest.approx(0.0, abs=1e-15)
    assert out["K0_bin60"] == pytest.approx(1 / 6, rel=1e-12) and out["K0_bin120"] == pytest.approx(1 / 6, rel=1e-12)
    assert out["H_over_W"] == pytest.approx(H / (SQ3 * F), rel=1e-12)
    assert out["K0_lattice"] == pytest.approx(out["K0_contacts"], rel=1e-12)
    # every interior grain has 2 horizontal and 4 inclined contacts: φ_xx = (2 + 4/4)/6, and the
    # stress-force-fabric K₀ = χ_xx/χ_zz = (2H + F)/(3F), exact in a lattice
    assert out["horizontal_contact_share"] == pytest.approx(1 / 3, rel=1e-12)
    assert out["fabric_xx"] == pytest.approx(0.5, rel=1e-12) and out["fabric_xz"] == pytest.approx(0.0, abs=1e-12)
    assert out["force_fabric_xx"] == pytest.approx((2 * H + F) / (2 * H + 4 * F), rel=1e-12)
    assert out["K0_sff"] == pytest.approx(out["K0_contacts"], rel=1e-12)
    assert out["coordination"] == pytest.approx(6.0)
    assert set(out) == set(FABRIC_VARIABLES)


@pytest.mark.quick
def test_the_horizontal_contacts_carry_all_of_k0_above_a_third():
    for H in (0.0, 1.0, 4.0):
        run, rows, cols = lattice(horizontal=H, inclined=2.0)
        out = fabric.decomposition(run, np.full(len(run.x), 2 * SQ3 * R**2), interior_bands(run, rows, cols))
        assert out["K0_contacts"] - 1 / 3 == pytest.approx(out["K0_horizontal"], abs=1e-12)


@pytest.mark.quick
def test_a_state_without_contacts_gives_nan():
    run, rows, cols = lattice()
    run.contacts = None
    out = fabric.decomposition(run, np.ones(len(run.x)), interior_bands(run, rows, cols))
    assert all(np.isnan(v) for v in out.values())


MEASUREMENT = {
    "control_volume": 2.5e-5,
    "points": {"O": [0.0, 0.04]},
    "profile": {"bin_height": 0.01, "wall_clearance": 0.02, "floor_clearance": 0.02, "surface_clearance": 0.02},
}
SIMULATION = {"mean_diameter": 0.01, "density": 2600.0, "gravity": 9.81}


@pytest.mark.skipif(not have_yade(), reason="needs yade")
@pytest.mark.parametrize("floor", [None, {"kind": "rough"}])
def test_parts_add_up_to_the_fitted_k0_of_a_real_packing(tmp_path, floor):
    cfg = {"n_particles": 300, "box_width": 0.15, "deposition": {"friction_deg": 30.0}}
    if floor:
        cfg["floor"] = floor
    proc, out = run_scene(cfg, 2, tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    fit = extract_run(read_run(out), MEASUREMENT, SIMULATION)["fit"]
    assert fit["n_bands"] >= 3
    assert fit["K0_contacts"] == pytest.approx(fit["K0"], rel=1e-12)
    parts = [fit[f"K0_bin{c}"] for c in (0, 30, 60, 90, 120, 150)]
    assert sum(parts) == pytest.approx(fit["K0"], rel=1e-12)
    assert fit["K0_horizontal"] + fit["K0_diagonal"] + fit["K0_rest"] == pytest.approx(fit["K0"], rel=1e-12)
    assert 2 < fit["coordination"] < 6.5 and 0 < fit["fabric_xx"] < 1 and 0 < fit["force_fabric_xx"] < 1
