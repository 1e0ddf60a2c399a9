"""The footing's response (granular.physics.response, structure) against answers worked out here: a
vertical chain of touching disks carrying a known force, a uniform and an antisymmetric stress field
on a lattice, a rotated triangular crystal, contacts of known forces, the weight of a real static
YADE packing."""

import numpy as np
import pytest
import yaml

from granular.io.runfile import Contacts, Run, read_run
from granular.physics import response, structure
from workflow_util import REPO

D = 0.01
R = D / 2
BOUNDARIES = {"floor": 0, "left_wall": 1, "right_wall": 2, "footing": 3}


def stress_from_contacts(x, h, ids, contacts):
    """Σ^m = −Σ_c (x^c − x^m) ⊗ F^c (F^c on m), the run file's definition (yade/FORMAT.md)."""
    index = {int(i): k for k, i in enumerate(ids)}
    S = np.zeros((len(ids), 2, 2))
    for (a, b), point, force in zip(contacts.id, contacts.point, contacts.force, strict=True):
        for body, sign in ((a, -1.0), (b, 1.0)):
            if int(body) in index:
                m = index[int(body)]
                S[m] -= np.outer(point - (x[m], h[m]), sign * force)
    return S


def state(x, h, contacts, meta, n_contacts=None):
    ids = np.arange(10, 10 + len(x))
    S = stress_from_contacts(x, h, ids, contacts)
    nc = np.full(len(x), 2, np.int32) if n_contacts is None else np.asarray(n_contacts, np.int32)
    return Run(meta=meta, id=ids, x=x, h=h, r=np.full(len(x), R), stress=S, n_contacts=nc, contacts=contacts)


def chain(force, n=40, width=0.1):
    """A vertical chain of n touching disks at x = 0 on the floor, weightless, squeezed by `force`
    (N/m) between the floor and the footing: every contact carries it."""
    x, h = np.zeros(n), R + D * np.arange(n)
    ids = np.arange(10, 10 + n)
    pairs = [(BOUNDARIES["floor"], ids[0])] + [(ids[k], ids[k + 1]) for k in range(n - 1)]
    pairs += [(BOUNDARIES["footing"], ids[-1])]
    points = [(0.0, 0.0)] + [(0.0, D * (k + 1)) for k in range(n - 1)] + [(0.0, n * D)]
    forces = [(0.0, force)] * n + [(0.0, -force)]  # on id2 by id1: up from below, down from the footing
    contacts = Contacts(np.array(pairs), np.array(points), np.array(forces), np.zeros((n + 1, 2)))
    meta = {"box": {"x_min": -width / 2, "x_max": width / 2, "floor_h": 0.0}, "boundary_ids": BOUNDARIES}
    return state(x, h, contacts, meta)


def test_a_chain_carrying_a_force_gives_that_force_across_every_slab():
    """Each disk of the chain has Σ_zz = 2 r F (two contacts r from its centre, F each), so a slab of
    thickness t holding t/D of them sums to t F: the slab force is F, its footing share F − F₀ and
    the load fraction (F − F₀)/P with P the footing's added force."""
    F0, P = 30.0, 170.0
    run = chain(F0 + P)
    assert np.allclose(run.stress[:, 1, 1], 2 * R * (F0 + P))
    run.preload = chain(F0)
    run.meta = dict(run.meta, footing={"force": [0.0, P], "x_center": 0.0, "bottom_h": 0.4, "width": 0.045})
    # slab centres off the grain centres: 0.053 ± 0.025 holds exactly 5 disks
    opt = {"slab_heights": [0.053, 0.303], "band_heights": [], "region_min_h": 1.0}  # no structure: a line has none
    out = response.run_response(run, D, 0.203, opt)
    assert out["slab"]["h"] == [0.053, 0.203, 0.303]
    assert np.allclose(out["slab"]["total_force"], F0 + P)
    assert np.allclose(out["slab"]["force"], P)
    assert np.allclose(out["slab"]["load_fraction"], 1.0)
    # a band h_b ± D holds two disks of the chain (both in the first |x| bin): σ = 2 · 2rF / (D·2D·2)
    band = np.array(out["band"]["stress"])
    assert band[0, 0, 3] == pytest.approx(2 * 2 * R * (F0 + P) / (4 * D**2))
    assert np.allclose(band[0, 1:], 0.0)


def test_a_slab_reaching_out_of_the_packing_is_nan():
    run = chain(100.0, n=20)  # top at 0.20 m
    got = response.slab_forces(run, [0.03, 0.02, 0.18, 0.0412], 5 * D, response.surface_bottom(run, D))
    assert np.isnan(got[1]) and np.isnan(got[2]) and np.allclose(got[[0, 3]], 100.0)


def test_without_contacts_the_slab_force_is_the_sum_over_the_grains_in_it():
    """A version-2 run file has no contacts: the grains with centre in the slab count whole (2rF each),
    exact for the chain when the slab holds whole disks (5 in 0.0412 ± 0.025 m) and off by the
    half-branches across its faces otherwise (4 centres in 0.0412 ± 0.0225 m: 4 · 2rF / 4.5 D = 0.89 F,
    where the branch shares give F)."""
    run = chain(100.0, n=20)
    assert response.slab_forces(run, [0.0412], 4.5 * D, 0.2)[0] == pytest.approx(100.0)
    run.contacts = None
    assert response.slab_forces(run, [0.0412], 5 * D, 0.2)[0] == pytest.approx(100.0)
    assert response.slab_forces(run, [0.0412], 4.5 * D, 0.2)[0] == pytest.approx(4 * 2 * R * 100.0 / (4.5 * D))


def lattice(columns=20, rows=20):
    ix, iz = np.meshgrid(np.arange(columns), np.arange(rows))
    return (ix.ravel() + 0.5) * D - columns * D / 2, (iz.ravel() + 0.5) * D


def test_band_bins_recover_a_uniform_stress_and_fold_an_antisymmetric_shear():
    """A square lattice of spacing D, each grain carrying σ D² (its cell): a bin of width D of the
    band h_b ± D (h_b between rows) holds 2 grains per side, 4 in all, over an area 4 D², so its
    mean stress is σ. A shear σ_xz that changes sign with x (as the strip load's) folds to the
    same value on both sides."""
    x, h = lattice()
    n = len(x)
    S = np.zeros((n, 2, 2))
    S[:, 0, 0], S[:, 1, 1] = 3e3 * D**2, 7e3 * D**2
    S[:, 0, 1] = S[:, 1, 0] = np.sign(x) * 1.5e3 * D**2
    meta = {"box": {"x_min": -0.1, "x_max": 0.1, "floor_h": 0.0}}
    run = Run(meta=meta, id=np.arange(n), x=x, h=h, r=np.full(n, R), stress=S, n_contacts=np.full(n, 4))
    edges = D * np.arange(11)
    sigma, count = response.band_stress(run, [0.1, 0.05], D, edges, top=0.2)
    assert np.all(count == 4)
    assert np.allclose(sigma[..., 0], 3e3) and np.allclose(sigma[..., 3], 7e3)
    assert np.allclose(sigma[..., 1], 1.5e3) and np.allclose(sigma[..., 2], 1.5e3)


def triangular(angle_deg, n=30):
    """A triangular crystal of spacing D turned counter-clockwise by angle_deg about the origin,
    cut to the box |x| < 0.1, 0 < h < 0.2."""
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    pts = np.stack([(i + 0.5 * j).ravel() * D, (np.sqrt(3) / 2 * j).ravel() * D], -1)
    t = np.radians(angle_deg)
    pts = pts @ np.array([[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]])
    pts[:, 1] += 0.1
    keep = (np.abs(pts[:, 0]) < 0.1 - R) & (pts[:, 1] > R) & (pts[:, 1] < 0.2 - R)
    return pts[keep, 0], pts[keep, 1]


@pytest.mark.parametrize("angle", [0.0, 10.0, -20.0])
def test_a_rotated_crystal_has_full_order_at_its_lattice_angle(angle):
    x, h = triangular(angle)
    meta = {"box": {"x_min": -0.1, "x_max": 0.1, "floor_h": 0.0}}
    run = Run(
        meta=meta,
        id=np.arange(len(x)),
        x=x,
        h=h,
        r=np.full(len(x), R),
        stress=np.zeros((len(x), 2, 2)),
        n_contacts=np.full(len(x), 6),
    )
    psi6, shared, got, n = structure.order(run, {"half_width": 0.05, "min_h": 0.05}, D)
    assert n > 20
    assert psi6 == pytest.approx(1.0, abs=1e-6) and shared == pytest.approx(1.0, abs=1e-6)
    assert got == pytest.approx(angle, abs=1e-6)


def test_rattlers_coordination_and_force_distribution_of_known_contacts():
    """Six grains in the region with 0, 1, 2, 3, 4, 5 contacts: rattlers (< 2) are 2 of 6, the
    others' mean is 3.5. Grain–grain contacts in the region with forces 1, 1, 1, 1, 2, 2, 4, 4 N/m
    (⟨f⟩ = 2: f/⟨f⟩ = 0.5 four times, 1 twice, 2 twice) give densities 4/(8·0.25) = 2 in [0.5, 0.75)
    and 1 in [1, 1.25) and [2, 2.25); a wall contact and a contact outside the region do not count."""
    x = np.array([-0.02, -0.01, 0.0, 0.01, 0.02, 0.03, 0.5])
    h = np.array([0.35, 0.35, 0.35, 0.36, 0.37, 0.38, 0.1])
    ids = np.arange(10, 17)
    forces = [1, 1, 1, 1, 2, 2, 4, 4, 100, 100]
    pairs = [(ids[k % 6], ids[(k + 1) % 6]) for k in range(8)] + [(BOUNDARIES["left_wall"], ids[0]), (ids[0], ids[6])]
    points = [(0.0, 0.36)] * 8 + [(0.0, 0.36), (0.3, 0.1)]
    normal = np.array([[0.0, f] for f in forces], float)
    contacts = Contacts(np.array(pairs), np.array(points), normal, np.zeros_like(normal))
    meta = {"box": {"x_min": -0.6, "x_max": 0.6, "floor_h": 0.0}}
    run = Run(
        meta=meta,
        id=ids,
        x=x,
        h=h,
        r=np.full(7, R),
        stress=np.zeros((7, 2, 2)),
        n_contacts=np.array([0, 1, 2, 3, 4, 5, 9]),
        contacts=contacts,
    )
    out = structure.region_structure(run, BOUNDARIES, {"half_width": 0.12, "min_h": 0.30}, D)
    assert out["n_grains"] == 6
    assert out["rattler_fraction"] == pytest.approx(2 / 6)
    assert out["coordination"] == pytest.approx(3.5)
    assert out["mean_normal_force"] == pytest.approx(2.0) and out["n_force_contacts"] == 8
    pdf = np.array(out["force_pdf"])
    expected = np.zeros(24)
    expected[[2, 4, 8]] = [2.0, 1.0, 1.0]
    assert np.allclose(pdf, expected)
    assert np.sum(pdf) * structure.FORCE_BIN == pytest.approx(1.0)


def test_the_schema_defaults_are_the_modules():
    schema = yaml.safe_load((REPO / "workflow" / "schemas" / "measurement.schema.yaml").read_text())
    props = schema["properties"]["response"]["properties"]
    assert {k: v["default"] for k, v in props.items()} == response.DEFAULTS


# ---------------------------------------------------------------------------------------------- #
# a real static packing: the smoke run's Case 1 (gravity only)
# ---------------------------------------------------------------------------------------------- #
def wall_supported_line_force(run, hp, density, gravity):
    """The vertical force across the line h = hp, from the grains above it: their weight minus the
    vertical force the side walls exert on them (the contacts' rows with a wall id)."""
    weight = density * np.pi * run.r**2 * gravity
    above = run.h > hp
    index = {int(i): k for k, i in enumerate(run.id)}
    c, ids = run.contacts, run.meta["boundary_ids"]
    force = c.force
    wall = 0.0
    for name in ("left_wall", "right_wall"):
        for row in np.nonzero((c.id == ids[name]).any(axis=1))[0]:
            a, b = (int(v) for v in c.id[row])
            grain, on = (index[b], force[row, 1]) if a == ids[name] else (index[a], -force[row, 1])
            wall += on if above[grain] else 0.0
    return weight[above].sum() - wall


def test_a_static_packing_carries_the_weight_above_each_slab_less_the_walls_share(smoke_run):
    """At rest under gravity alone (Case 1, total Σ^m_zz, no pre-load) the slab force is the mean over
    the slab of the force across its lines, the weight of the grains above minus what the walls carry
    on them; what remains is the packing's own imbalance at rest (unbalanced force < 1 %). The sum over
    the grains with centre in the slab (without the branch shares) errs by up to ~7 % here."""
    workdir, configfile = smoke_run
    scene = yaml.safe_load(configfile.read_text())["scenes"]["case1"]
    sim = scene["simulation"]
    errors = []
    for path in sorted((workdir / "results" / "smoke" / "case1" / "runs").glob("*.npz")):
        run = read_run(path)
        out = response.run_response(run, D, 0.06, scene["measurement"]["response"])
        t = out["slab"]["thickness"]
        for hs, got in zip(out["slab"]["h"], out["slab"]["total_force"], strict=True):
            if not np.isfinite(got):
                continue
            lines = np.linspace(hs - t / 2, hs + t / 2, 401)
            want = np.mean([wall_supported_line_force(run, hp, sim["density"], sim["gravity"]) for hp in lines])
            errors.append((got - want) / want)
        assert all(np.isnan(out["slab"]["force"]))  # no footing: no load share
    assert len(errors) >= 6
    assert max(abs(e) for e in errors) < 0.01, errors
