"""The footing's response (granular.physics.response, structure; granular.analysis.response) against
answers worked out here: a vertical chain of touching disks carrying a known force, a uniform and an
antisymmetric stress field on a lattice, a rotated triangular crystal, contacts of known forces, the
weight of a real static YADE packing, the strip load's closed form and Student's t."""

import json

import numpy as np
import pytest
import yaml
from scipy import integrate, stats

from granular.analysis import response as ensemble_response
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


@pytest.mark.quick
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


@pytest.mark.quick
def test_a_slab_reaching_out_of_the_packing_is_nan():
    run = chain(100.0, n=20)  # top at 0.20 m
    got = response.slab_forces(run, [0.03, 0.02, 0.18, 0.0412], 5 * D, response.surface_bottom(run, D))
    assert np.isnan(got[1]) and np.isnan(got[2]) and np.allclose(got[[0, 3]], 100.0)


@pytest.mark.quick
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


@pytest.mark.quick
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


@pytest.mark.quick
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


@pytest.mark.quick
def test_rattlers_coordination_and_force_distribution_of_known_contacts():
    """Six grains in the region with 0, 1, 2, 3, 4, 5 contacts: rattlers (< 2) are 2 of 6, the
    others' mean is 3.5. Grain–grain contacts in the region with forces 1, 1, 1, 1, 2, 2, 4, 4 N/m
    (⟨f⟩ = 2: f/⟨f⟩ = 0.5 four times, 1 twice, 2 twice) give densities 4/(8·0.25) = 2 in [0.5, 0.75)
    and 1 in [1, 1.25) and [2, 2.25); a wall's, a rough floor disk's and a contact outside the region do not
    count."""
    x = np.array([-0.02, -0.01, 0.0, 0.01, 0.02, 0.03, 0.5])
    h = np.array([0.35, 0.35, 0.35, 0.36, 0.37, 0.38, 0.1])
    ids = np.arange(10, 17)
    forces = [1, 1, 1, 1, 2, 2, 4, 4, 100, 100, 100]
    floor_disk = 999  # a rough floor's fixed disk: boundary, in neither the grains nor boundary_ids
    pairs = [(ids[k % 6], ids[(k + 1) % 6]) for k in range(8)]
    pairs += [(BOUNDARIES["left_wall"], ids[0]), (ids[0], ids[6]), (floor_disk, ids[1])]
    points = [(0.0, 0.36)] * 8 + [(0.0, 0.36), (0.3, 0.1), (0.0, 0.36)]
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
    out = structure.region_structure(run, {"half_width": 0.12, "min_h": 0.30}, D)
    assert out["n_grains"] == 6
    assert out["rattler_fraction"] == pytest.approx(2 / 6)
    assert out["coordination"] == pytest.approx(3.5)
    assert out["mean_normal_force"] == pytest.approx(2.0) and out["n_force_contacts"] == 8
    pdf = np.array(out["force_pdf"])
    expected = np.zeros(24)
    expected[[2, 4, 8]] = [2.0, 1.0, 1.0]
    assert np.allclose(pdf, expected)
    assert np.sum(pdf) * structure.FORCE_BIN == pytest.approx(1.0)


@pytest.mark.quick
def test_the_schema_defaults_are_the_modules():
    schema = yaml.safe_load((REPO / "workflow" / "schemas" / "measurement.schema.yaml").read_text())
    props = schema["properties"]["response"]["properties"]
    assert {k: v["default"] for k, v in props.items()} == response.DEFAULTS


# ---------------------------------------------------------------------------------------------- #
# the ensemble side
# ---------------------------------------------------------------------------------------------- #
@pytest.mark.quick
def test_the_load_interval_is_students_t_over_packings():
    values = np.array([0.71, 0.83, 0.94, 0.62, 0.88])
    arr = {
        "slab_h": [0.35],
        "thickness": 0.05,
        "load_fraction": values[:, None],
        "force": 2000 * values[:, None],
        "total_force": 5000 + 2000 * values[:, None],
        "footing_force": np.full(5, 2000.0),
    }
    row = ensemble_response.load_rows(arr)[0]
    half = stats.t.ppf(0.975, 4) * np.std(values, ddof=1) / np.sqrt(5)
    assert row["load_fraction"] == pytest.approx(values.mean())
    assert row["load_fraction_lo"] == pytest.approx(values.mean() - half)
    assert row["load_fraction_hi"] == pytest.approx(values.mean() + half)


def boussinesq_strip_zz(x, z, p, a):
    """σ_zz of the strip load in its (α, δ) form: (p/π)[α + sin α cos(α + 2δ)], α the angle the strip
    subtends at (x, z), δ the angle from the vertical to its near edge (Poulos & Davis 1974)."""
    t1, t2 = np.arctan2(x + a, z), np.arctan2(x - a, z)
    alpha, delta = t1 - t2, t2
    return p / np.pi * (alpha + np.sin(alpha) * np.cos(alpha + 2 * delta))


@pytest.mark.quick
def test_the_continuum_fraction_is_the_strip_loads_force_across_the_box():
    a, L, H = 0.0225, 1.0, 0.46
    params = {"H": np.array([H]), "x0": np.array([0.0])}
    got = ensemble_response.continuum_fraction(params, a, [0.35, 0.15], L)[0]
    for g, hs in zip(got, (0.35, 0.15), strict=True):
        want = integrate.quad(lambda x, hs=hs: boussinesq_strip_zz(x, H - hs, 1.0, a), -L / 2, L / 2)[0] / (2 * a)
        assert g == pytest.approx(want, rel=1e-4)
    wide = ensemble_response.continuum_fraction(params, a, [0.15], 2000.0, n=200001)[0, 0]
    assert wide == pytest.approx(1.0, abs=1e-3)  # the half-space carries the whole load at every depth


@pytest.mark.quick
def test_the_continuum_bin_mean_is_the_fields_mean_over_the_folded_bin():
    a, H, p = 0.0225, 0.46, 44400.0
    params = {"H": np.array([H]), "gamma": np.array([2.0e4]), "K0": np.array([0.8]), "p": np.array([p])}
    params["x0"], params["h_base"] = np.array([0.0]), np.array([H])
    delta, total = ensemble_response.continuum_bins(params, a, [0.35], D, [0.035], D)
    want = integrate.dblquad(lambda z, x: boussinesq_strip_zz(x, z, p, a), 0.03, 0.04, H - 0.36, H - 0.34)[0]
    assert delta[0, 0, 0, 3] == pytest.approx(want / (D * 2 * D), rel=2e-3)
    assert total[0, 0, 0, 3] - delta[0, 0, 0, 3] == pytest.approx(2.0e4 * (H - 0.35), rel=1e-9)
    assert abs(delta[0, 0, 0, 1]) > 0  # the shear of the right side, folded: not cancelled by the left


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


def test_the_smoke_datasets_hold_the_response_with_units(smoke_run):
    import xarray as xr

    workdir, _ = smoke_run
    results = workdir / "results" / "smoke"
    with xr.open_dataset(results / "case2" / "ensemble.nc") as ds:
        assert ds.attrs["format"] == "ensemble-3"
        assert ds["slab_load_fraction"].dims == ("run", "slab") and ds["slab_force"].attrs["units"] == "N/m"
        assert ds["band_delta_stress"].dims == ("run", "band", "xbin", "component")
        assert ds["band_delta_stress"].attrs["units"] == "Pa"
        assert ds["region_lattice_angle"].attrs["units"] == "degree"
        assert ds["region_force_pdf"].dims == ("run", "state", "fbin")
        frac = ds["slab_load_fraction"].values
        assert np.isfinite(frac).any() and np.all(frac[np.isfinite(frac)] > 0)
        assert np.isfinite(ds["region_psi6"].sel(state="preload").values).all()
    with xr.open_dataset(results / "case1" / "ensemble.nc") as ds:
        assert np.isnan(ds["slab_load_fraction"].values).all()
        assert np.isfinite(ds["slab_total_force"].values).any()
    for name in ("load_by_depth", "response_profile", "structure"):
        assert (results / "case2" / "tables" / f"{name}.csv").stat().st_size > 0
        assert (results / "case2" / "figures" / f"{name}.png").stat().st_size > 0
    table = (results / "case2" / "tables" / "load_by_depth.csv").read_text().splitlines()
    assert table[0].startswith("slab_h,thickness,M,load_fraction")
    assert json.loads((results / "case2" / "extract" / "1.json").read_text())["response"]["slab"]["h"]


def test_run_files_give_the_tables_the_dataset_gives(smoke_run):
    """runs_tables (the bench's entry: run files through the workflow's extraction) and scene_tables
    (the workflow's: ensemble.nc) are one computation."""
    import xarray as xr

    workdir, configfile = smoke_run
    scene = yaml.safe_load(configfile.read_text())["scenes"]["case2"]
    results = workdir / "results" / "smoke" / "case2"
    paths = sorted((results / "runs").glob("*.npz"), key=lambda p: int(p.stem))
    from_runs = ensemble_response.runs_tables(paths, scene["measurement"], scene["simulation"])
    with xr.open_dataset(results / "ensemble.nc") as ds:
        from_ds = ensemble_response.scene_tables(ds.load())
    for key in ("load", "profile", "structure"):
        a, b = from_runs[key], from_ds[key]
        assert len(a) == len(b) and a[0].keys() == b[0].keys()
        for ra, rb in zip(a, b, strict=True):
            for k, v in ra.items():
                assert (
                    v == rb[k]
                    or (isinstance(v, float) and np.isnan(v) and np.isnan(rb[k]))
                    or v == pytest.approx(rb[k], rel=1e-9)
                ), (key, k)
