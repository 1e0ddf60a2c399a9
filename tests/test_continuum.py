"""The continuum module against hand results and independent integrations."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

from granular.physics import continuum
from granular.scene import reflected

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

HANDMADE = Path(__file__).resolve().parent / "yade_handmade_contacts.py"


def measure_handmade(tmp_path, young, grains, floor=False, poisson=0.5):
    """yade/measure.final on a hand-made YADE configuration (tests/yade_handmade_contacts.py): the
    disks `grains` [(x, z, r)] placed as given, one force computation, nothing moves."""
    from scene_util import YADE, have_yade

    assert have_yade(), "needs Debian's yade and unshare (tools/install.sh)"
    spec, out = tmp_path / "spec.json", tmp_path / "out.json"
    spec.write_text(json.dumps({"young": young, "poisson": poisson, "grains": grains, "floor": floor}))
    proc = subprocess.run(YADE + [str(HANDMADE), str(spec), str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and out.exists(), proc.stdout[-2000:] + proc.stderr[-4000:]
    res = json.loads(out.read_text())
    assert res["moved"] == 0.0
    return res


def test_square_lattice_from_yade_contacts(tmp_path):
    """3 × 3 equal disks of radius R in a square arrangement: horizontal neighbours overlap by δx,
    vertical ones by δz (diagonals are 0.4 R apart: no contact), the bottom row on a floor wall by δw.
    The law is linear, F = k_n δ along the line of centres with k_n = 2E·R·R/(R + R) = E·R (disk–disk)
    and E·R (disk–wall), and a disk–disk contact point is δ/2 inside each disk. So the centre
    grain has Σ_xx = 2 (R − δx/2) k_n δx = E R δx (2R − δx), Σ_zz = E R δz (2R − δz), Σ_xz = Σ_zx = 0,
    compression positive; the floor carries −3 E R δw. Computed here by hand, measured by measure.py."""
    E, R, dx, dz, dw = 1e9, 0.005, 1e-5, 2e-5, 3e-6
    x0 = 0.3  # away from the origin: branch vectors, not positions
    grains = [[x0 + i * (2 * R - dx), R - dw + j * (2 * R - dz), R] for j in range(3) for i in range(3)]
    res = measure_handmade(tmp_path, E, grains, floor=True)
    sigma = np.array(res["stress"])
    centre = sigma[4]
    want_xx, want_zz = E * R * dx * (2 * R - dx), E * R * dz * (2 * R - dz)
    scale = max(want_xx, want_zz)
    # positions of ~0.3 m differenced to ~1e-5 m overlaps lose ~5 digits of 16: allow 1e-9 of the scale
    np.testing.assert_allclose(centre, [[want_xx, 0], [0, want_zz]], rtol=1e-9, atol=1e-9 * scale)
    assert res["n_contacts"] == [3, 4, 3, 3, 4, 3, 2, 3, 2]
    # a corner grain on the floor: one horizontal, one vertical neighbour, and the floor below it.
    # Ig2_Wall_Sphere_ScGeom puts the contact point on the wall plane (h = 0), so that branch is
    # (0, −(R − δw)) ⊗ force (0, E R δw) and adds (R − δw)·E R δw to Σ_zz
    want_corner = np.diag([E * R * dx * (R - dx / 2), E * R * dz * (R - dz / 2) + E * R * dw * (R - dw)])
    np.testing.assert_allclose(sigma[0], want_corner, rtol=1e-9, atol=1e-9 * scale)
    assert res["reactions"]["floor"] == pytest.approx([0.0, -3 * E * R * dw], rel=1e-9, abs=1e-9)
    # and it is already in principal axes (θ = 0), 11 = zz, 33 = xx
    comp = continuum.components(centre, continuum.rotation_angle(centre))
    assert comp["11"] == pytest.approx(want_zz, rel=1e-9) and comp["33"] == pytest.approx(want_xx, rel=1e-9)
    assert comp["13"] == pytest.approx(0.0, abs=1e-9 * scale)


def test_triangular_cluster_from_yade_contacts(tmp_path):
    """A centre disk (R0) and six smaller ones (Rk, 0.8 R0) around it at 60° steps, the ring turned by
    10° and every overlap δk different, so the centre's Σ has shear components; the ring's disks are
    0.8·2R0·sin 30° ≈ 1.1 (2 Rk) apart and do not touch. By hand, for any grain m and each contact
    with j: F on m = −k_n δ n (n from m to j), k_n = 2E Rm Rj/(Rm + Rj), branch (Rm − δ/2) n, so
    Σ^m = Σ_c k_n δ (Rm − δ/2) n ⊗ n (symmetric; compression positive)."""
    E, R0, Rk = 1e9, 0.005, 0.004
    deltas = np.array([1.0, 2.5, 0.5, 3.0, 1.5, 2.0]) * 1e-5
    angles = np.radians(10 + 60 * np.arange(6))
    c = np.array([0.02, 0.1])
    grains = [[*c, R0]] + [
        [*(c + (R0 + Rk - d) * np.array([np.cos(a), np.sin(a)])), Rk] for d, a in zip(deltas, angles, strict=True)
    ]
    res = measure_handmade(tmp_path, E, grains)
    sigma = np.array(res["stress"])
    kn = 2 * E * R0 * Rk / (R0 + Rk)
    want = np.zeros((7, 2, 2))
    for k, (d, a) in enumerate(zip(deltas, angles, strict=True), start=1):
        n = np.array([np.cos(a), np.sin(a)])
        want[0] += kn * d * (R0 - d / 2) * np.outer(n, n)
        want[k] += kn * d * (Rk - d / 2) * np.outer(n, n)
    scale = np.abs(want).max()
    assert abs(want[0, 0, 1]) > 0.05 * scale  # the check has shear to get right
    np.testing.assert_allclose(sigma, want, rtol=1e-9, atol=1e-9 * scale)
    assert res["n_contacts"] == [6] + [1] * 6


def flamant_strip_h_up(x, h, h_surface, p, a, x0=0.0):
    """Strip load as the integral of Flamant's line-load solution, written directly in the data's
    frame (x, h) with h UP (independent of continuum.py): a line load P = p dξ at the surface point
    (ξ, h_surface) gives a purely radial stress σ_rr = 2P cos β/(π r) (compression positive) along
    n = (x − ξ, h − h_surface)/r, cos β = z'/r with z' = h_surface − h, i.e. σ = σ_rr n ⊗ n:
    σ_xx = 2P dx² z'/(π r⁴), σ_hh = 2P z'³/(π r⁴), σ_xh = 2P dx (−z') z'/(π r⁴)."""
    zp = h_surface - h

    def f(i, j):
        def integrand(xi):
            n = np.array([x - xi, h - h_surface])
            r2 = n @ n
            return 2 * p * zp / (np.pi * r2 * r2) * n[i] * n[j]

        return integrate.quad(integrand, x0 - a, x0 + a, epsabs=1e-13 * p, epsrel=1e-9, limit=200)[0]

    return f(0, 0), f(1, 1), f(0, 1)


H_SURF = 0.45


def one_packing(x, h, H, gamma, K0, p=0.0, a=0.0, x0=0.0, h_load=None):
    """continuum.packing_tensors (what the analysis calls) for one packing's parameters at the
    points (x, h) of any shape: every point is a packing with the same parameters."""
    x, h = np.broadcast_arrays(np.asarray(x, float), np.asarray(h, float))
    n = x.size
    params = {"H": np.full(n, H), "gamma": np.full(n, gamma), "K0": np.full(n, K0)}
    if p:
        params.update(p=np.full(n, p), x0=np.full(n, x0), h_base=np.full(n, H if h_load is None else h_load))
    level = "surface" if h_load is None else "base"
    return continuum.packing_tensors(x.ravel(), h.ravel(), params, a, level).reshape(x.shape + (2, 2))


POINTS = [
    (0.0, 0.1),
    (0.08, 0.12),
    (0.15, 0.12),
    (-0.08, 0.12),
    (-0.15, 0.3),
    (0.01, 0.005),
    (0.5, 0.4),
    (0.0225, 0.03),
    (-0.0225, 0.03),
]


@pytest.mark.parametrize("x, zp", POINTS)
def test_strip_load_matches_flamant_integral_in_the_data_frame(x, zp):
    p, a = 44400.0, 0.0225
    h = H_SURF - zp
    got = continuum.strip_load_stress(x, zp, p, a)
    want = flamant_strip_h_up(x, h, H_SURF, p, a)
    np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-9 * p)
    # and through packing_tensors (no gravity), as the analysis calls it
    T = one_packing(x, h, H_SURF, 0.0, 0.0, p, a)
    np.testing.assert_allclose([T[0, 0], T[1, 1], T[0, 1]], want, rtol=1e-7, atol=1e-9 * p)
    # physical sign in (x, h-up): the load pushes grains away from the footing, σ_xh < 0 right of it
    if abs(x) > 1e-12:
        assert np.sign(want[2]) == -np.sign(x)


def _divergence(x, h, step, **kw):
    """Central finite differences of the field packing_tensors gives (one_packing) in (x, h):
    (∂σ_xx/∂x + ∂σ_xh/∂h, ∂σ_xh/∂x + ∂σ_hh/∂h)."""

    def T(xx, hh):
        return one_packing(xx, hh, **kw)

    dTdx = (T(x + step, h) - T(x - step, h)) / (2 * step)
    dTdh = (T(x, h + step) - T(x, h - step)) / (2 * step)
    return dTdx[..., 0, 0] + dTdh[..., 0, 1], dTdx[..., 1, 0] + dTdh[..., 1, 1]


@pytest.mark.parametrize("x0, h_load", [(0.0, None), (0.004, 0.43)], ids=["centred-at-surface", "offset-at-base"])
def test_total_field_is_in_equilibrium_in_the_data_frame(x0, h_load):
    """∂σ_xx/∂x + ∂σ_xh/∂h = 0 and ∂σ_xh/∂x + ∂σ_hh/∂h = −γ (compression positive, gravity along −h),
    on a grid of 9 × 8 points for both signs of x, under and beside the footing, gravity + load.

    Tolerance: 1e-6 of the local stress gradient scale γ + p/z'. The central-difference error at
    step 1e-6 m is ~ step²·p/z'³ ≲ 1e-8 of that scale (z' ≥ 0.02 m) and rounding ~ 1e-16·σ/step
    ≲ 1e-8 of it; the wrong (depth-frame) sign of σ_xh leaves residuals of order 2|∂σ_xh/∂h|,
    i.e. ~0.1–1 of p/z' (checked: the flipped sign fails this test)."""
    H, gamma, K0, p, a = 0.45, 2.05e4, 0.6, 44400.0, 0.0225
    level = H if h_load is None else h_load
    xs = np.array([-0.3, -0.12, -0.05, -0.015, 0.0, 0.015, 0.05, 0.12, 0.3]) + x0
    depths = np.array([0.02, 0.03, 0.05, 0.08, 0.12, 0.2, 0.3, 0.4])
    X, Zp = np.meshgrid(xs, depths)
    Hh = level - Zp
    rx, rh = _divergence(X, Hh, 1e-6, H=H, gamma=gamma, K0=K0, p=p, a=a, x0=x0, h_load=h_load)
    scale = gamma + p / Zp
    assert np.max(np.abs(rx) / scale) < 1e-6, np.max(np.abs(rx) / scale)
    assert np.max(np.abs(rh + gamma) / scale) < 1e-6, np.max(np.abs(rh + gamma) / scale)
    # both signs of x are on the grid, and the load's shear matters there (the test has power)
    sxz = one_packing(X, Hh, H, gamma, K0, p, a, x0, h_load)[..., 0, 1]
    assert np.any(sxz > 0.01 * p) and np.any(sxz < -0.01 * p)


@pytest.mark.parametrize("x, zp", POINTS)
def test_strip_load_principal_stresses(x, zp):
    p, a = 44400.0, 0.0225
    T = continuum.tensor(*continuum.strip_load_stress(x, zp, p, a))
    s1, s3, theta = continuum.principal_stresses(T)
    # the closed form of the strip load's principal stresses: (p/π)(α ± sin α), α the angle the
    # strip subtends at the point
    alpha = np.arctan((x + a) / zp) - np.arctan((x - a) / zp)
    w1, w3 = p / np.pi * (alpha + np.sin(alpha)), p / np.pi * (alpha - np.sin(alpha))
    assert s1 == pytest.approx(w1, rel=1e-10)
    assert s3 == pytest.approx(w3, rel=1e-10, abs=1e-9 * p)
    # the rotation θ diagonalises the tensor and puts σ₁ on axis 1
    t11, t33, t13 = continuum.rotate(T, theta)
    assert t11 == pytest.approx(s1) and t33 == pytest.approx(s3, abs=1e-9 * p)
    assert abs(t13) < 1e-9 * p


def test_strip_load_offset_and_mirror_symmetry():
    p, a = 1.0, 0.02
    xx, zz, xz = continuum.strip_load_stress(0.08, 0.1, p, a)
    mxx, mzz, mxz = continuum.strip_load_stress(-0.08, 0.1, p, a)
    assert (mxx, mzz) == pytest.approx((xx, zz)) and mxz == pytest.approx(-xz)
    T = continuum.tensor(xx, zz, xz)
    np.testing.assert_allclose(reflected(T), continuum.tensor(mxx, mzz, mxz), atol=1e-15)
    # shifting the footing by x0 is shifting the point by −x0
    assert continuum.strip_load_stress(0.09, 0.1, p, a, x0=0.01) == pytest.approx((xx, zz, xz))


def test_gravity_principal_axes_and_shear_ratio():
    T = one_packing(0.0, 0.1, H=0.5, gamma=2.0e4, K0=0.5)
    assert T[1, 1] == pytest.approx(8000.0) and T[0, 0] == pytest.approx(4000.0) and T[0, 1] == 0
    s1, s3, theta = continuum.principal_stresses(T)
    assert (s1, s3, theta) == pytest.approx((8000.0, 4000.0, 0.0))
    assert continuum.shear_ratio(s1, s3) == pytest.approx(1 / 3)
    # above the surface: nothing
    assert np.all(one_packing(0.0, 0.6, H=0.5, gamma=2.0e4, K0=0.5) == 0)


def test_rotation_angle_convention():
    # σ₁ along e₁ = (−sin θ, cos θ) for θ = 0.3: build T = σ₁ e₁e₁ + σ₃ e₃e₃
    th = 0.3
    e1, e3 = np.array([-np.sin(th), np.cos(th)]), np.array([np.cos(th), np.sin(th)])
    T = 5.0 * np.outer(e1, e1) + 2.0 * np.outer(e3, e3)
    s1, s3, theta = continuum.principal_stresses(T)
    assert (s1, s3, theta) == pytest.approx((5.0, 2.0, th))


def test_boundary_check():
    # the study's Case 2 box: L = 1 m, H ≈ 0.45 m, 2a = 0.045 m. The walls are far enough; the floor
    # is not: under the footing σ_zz ≈ 2P/(πH) with P = 2ap, i.e. ≈ 0.064 p > 0.05 p
    res = continuum.boundary_load_ratio(1.0, 0.45, 44400.0, 0.0225)
    assert res["walls"] < 0.05 and not res["ok"]
    assert res["floor"] == pytest.approx(2 / np.pi * 2 * 0.0225 / 0.45, rel=0.02)
    # the wall value is the line-load maximum 2P/π · 3√3/(16 x) at x = L/2
    assert res["walls"] == pytest.approx(2 / np.pi * 0.045 * 3 * np.sqrt(3) / 16 / 0.5, rel=0.02)
    assert continuum.boundary_load_ratio(1.0, 0.7, 44400.0, 0.0225)["ok"]
    # a box only 4 footing widths wide and deep fails
    assert not continuum.boundary_load_ratio(0.18, 0.09, 1.0, 0.0225)["ok"]
    assert continuum.boundary_load_ratio(1.0, 0.45, 0.0, 0.0225)["max"] == 0.0


def test_packing_tensors_one_continuum_per_packing():
    rng = np.random.default_rng(3)
    n, a = 50, 0.0225
    params = {
        "H": 0.46 + rng.normal(0, 0.003, n),
        "gamma": 2.05e4 + rng.normal(0, 100, n),
        "K0": 0.55 + rng.normal(0, 0.01, n),
        "p": 44400 * (1 + rng.normal(0, 0.01, n)),
        "x0": rng.normal(0, 5e-4, n),
        "h_base": 0.43 + rng.normal(0, 0.002, n),
    }
    for level, key in (("surface", "H"), ("base", "h_base")):
        T = continuum.packing_tensors(0.08, 0.35, params, a, level)
        for i in range(0, n, 7):
            # gravity (γ(H − h) vertical, K₀ times it horizontal) plus the strip load at that
            # packing's level, by the independent Flamant integral
            depth = params["H"][i] - 0.35
            load = flamant_strip_h_up(0.08, 0.35, params[key][i], params["p"][i], a, params["x0"][i])
            want = np.array(
                [
                    [params["K0"][i] * params["gamma"][i] * depth + load[0], load[2]],
                    [load[2], params["gamma"][i] * depth + load[1]],
                ]
            )
            np.testing.assert_allclose(T[i], want, rtol=1e-7, atol=1e-9 * 44400)
    # Case 1 (no load keys, or NaN load) and a NaN parameter
    T1 = continuum.packing_tensors(0.0, 0.1, {k: params[k] for k in ("H", "gamma", "K0")})
    np.testing.assert_allclose(T1[:, 1, 1], params["gamma"] * (params["H"] - 0.1))
    bad = dict(params, gamma=np.where(np.arange(n) == 4, np.nan, params["gamma"]))
    T = continuum.packing_tensors(0.0, 0.35, bad, a, "base")
    assert np.isnan(T[4]).all() and np.isfinite(np.delete(T, 4, axis=0)).all()
    with pytest.raises(ValueError, match="load_level"):
        continuum.packing_tensors(0.0, 0.35, params, a, "footing")


def test_expected_summary_joint_spread_against_closed_form():
    """Case 1 at O with γH fixed by the weight (γ = W/H per packing): Σ_zz = γ(H − h)V^c =
    W(1 − h/H)V^c, so one packing's expected value moves with H only, by W h V^c/H² per metre, far
    less than drawing H and γ independently would say. Oracle: the closed form evaluated per packing
    with numpy (quantiles, mean, sd/√n)."""
    rng = np.random.default_rng(7)
    n, vc, h, W = 400, 2.5e-5, 0.10, 2.05e4 * 0.46
    H = 0.46 + rng.normal(0, 0.003, n)
    params = {"H": H, "gamma": W / H, "K0": np.full(n, 0.55)}
    E = continuum.packing_tensors(0.0, h, params) * vc
    summary, comps, frame = continuum.expected_summary(E, 0.95)
    zz = W * (1 - h / H) * vc
    assert frame == pytest.approx(0.0, abs=1e-15)
    assert summary["zz"]["expected"] == pytest.approx(zz.mean(), rel=1e-12)
    assert summary["zz"]["expected_se"] == pytest.approx(zz.std(ddof=1) / np.sqrt(n), rel=1e-10)
    assert summary["zz"]["interval"] == pytest.approx(list(np.quantile(zz, [0.025, 0.975])), rel=1e-12)
    np.testing.assert_allclose(comps["11"], zz, rtol=1e-12)
    # linearised width of the one-packing interval: 2·1.96·W h V^c sd(H)/H² (the sample's sd and mean
    # of H); the independent-draw width would be ~ 2·1.96·V^c·sqrt((γ sd H)² + ((H − h) sd γ)²)
    lin = 2 * 1.96 * W * h * vc * np.std(H, ddof=1) / np.mean(H) ** 2
    width = summary["zz"]["interval"][1] - summary["zz"]["interval"][0]
    # the width between the 2.5 % and 97.5 % quantiles of 400 normal values scatters by 4.7 % (SE, by
    # simulation) around 2·1.96 sd: allow 4 SE = 19 %
    assert width == pytest.approx(lin, rel=4 * 0.047)
    sd_gamma = np.std(W / H)
    independent = 2 * 1.96 * vc * np.hypot(W / 0.46 * 0.003, (0.46 - h) * sd_gamma)
    assert independent > 3 * width


def test_expected_summary_fixed_frame_and_shear():
    """The fixed frame is the principal frame of the mean expected tensor: there the mean expected
    Σ₁₃ vanishes although one packing's E₁₃ need not; a frame given explicitly is used as is."""
    rng = np.random.default_rng(11)
    n, a, vc = 200, 0.0225, 2.5e-5
    params = {
        "H": 0.46 + rng.normal(0, 0.003, n),
        "gamma": np.full(n, 2.05e4),
        "K0": np.full(n, 0.55),
        "p": np.full(n, 44400.0),
        "x0": rng.normal(0, 0.003, n),
        "h_base": np.full(n, 0.43),
    }
    E = continuum.packing_tensors(0.08, 0.35, params, a) * vc
    summary, comps, frame = continuum.expected_summary(E, 0.95)
    assert frame == pytest.approx(continuum.rotation_angle(E.mean(axis=0)))
    assert summary["13"]["expected"] == pytest.approx(0.0, abs=1e-12 * summary["11"]["expected"])
    assert summary["13"]["sd"] > 1e-3 * summary["11"]["expected"]  # x0 moves the per-packing axes
    assert summary["xz"]["expected"] < 0 and summary["theta"]["expected"] > 0  # right of the footing, h up
    other, _, _ = continuum.expected_summary(E, 0.95, theta=0.1)
    assert other["theta"]["expected"] == pytest.approx(frame)  # θ̄ is the data's, whatever the frame
    # the given frame is used as is: its components by the frame's unit vectors (e₁ = (−sin θ, cos θ),
    # e₃ = (cos θ, sin θ) in (x, h)), computed here, Σ_ab = e_aᵀ sym(E) e_b
    e1, e3 = np.array([-np.sin(0.1), np.cos(0.1)]), np.array([np.cos(0.1), np.sin(0.1)])
    sym = (E + np.swapaxes(E, 1, 2)) / 2
    for key, (u, v) in {"11": (e1, e1), "33": (e3, e3), "13": (e1, e3)}.items():
        assert other[key]["expected"] == pytest.approx(np.mean(np.einsum("i,nij,j->n", u, sym, v))), key
    # and it is not the principal frame: there Σ₁₃ would vanish
    assert abs(other["13"]["expected"]) > 1e-2 * abs(other["11"]["expected"])
    # NaN tensors are left out; nothing left: NaN summary
    E[3] = np.nan
    assert continuum.expected_summary(E)[0]["zz"]["n"] == n - 1
    assert np.isnan(continuum.expected_summary(np.full((2, 2, 2), np.nan))[0]["zz"]["expected"])


def test_bearing_capacity_factors_against_tabulated_values():
    """Oracle: the tabulated Prandtl N_q and Vesić N_γ (e.g. Das, Principles of Foundation
    Engineering, table 4.2): φ = 30°: N_q = 18.40, N_γ = 22.40; φ = 20°: 6.40, 5.39."""
    from granular.physics.continuum import bearing_capacity

    for phi, n_q, n_gamma in ((30.0, 18.40, 22.40), (20.0, 6.40, 5.39)):
        assert bearing_capacity(1.0, 2.0, phi) == pytest.approx(n_gamma, rel=2e-3)  # ½ γ B N_γ, γB = 2
        assert bearing_capacity(1.0, 0.0, phi, depth=1.0) == pytest.approx(n_q, rel=2e-3)
