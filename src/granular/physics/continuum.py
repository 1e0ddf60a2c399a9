"""The continuum side of the study, in one place (see docs/science.md, "Continuum solution").

Conventions (the same as the run files and ensemble.nc):

* 2D, x horizontal, h height above the floor (pointing UP), depth z' = H − h below the free surface
  at height H; every tensor here is in the (x, h) frame, "z" in a component name means h (up);
* compression positive; gravity acts along −h, so a field in this frame satisfies
  ∂σ_xx/∂x + ∂σ_xz/∂h = 0 and ∂σ_xz/∂x + ∂σ_zz/∂h = −γ;
* a stress tensor is an array (..., 2, 2) indexed (x, z): T[..., 0, 0] = σ_xx, T[..., 1, 1] = σ_zz,
  T[..., 0, 1] = σ_xz (first index: branch-vector direction, as in Σ_ij of the run file).

Principal axes. The major principal stress σ₁ is (under gravity with K₀ < 1) the vertical one, so the
principal frame is named after it: e₁ is the major direction, e₃ the minor one. The rotation angle θ
is the counter-clockwise angle (from +x towards +z) that turns the (x, z) frame into the (3, 1)
frame:

    e₃ = ( cos θ, sin θ),   e₁ = (−sin θ, cos θ),   θ ∈ (−π/2, π/2],
    tan 2θ = 2 σ_xz / (σ_xx − σ_zz),

θ = 0 for pure gravity (e₁ = z, e₃ = x). Components in the principal frame are named 11, 33, 13
with Σ₁₃ = e₁ · Σ · e₃; sample tensors are symmetrised, (Σ + Σᵀ)/2, before the rotation (their
antisymmetric part, a couple from tangential forces, is not a stress of the continuum and has no
principal axes), so Σ₁₃ = Σ₃₁.
"""

import numpy as np

COMPONENTS_XZ = ("xx", "zz", "xz")
COMPONENTS_PRINCIPAL = ("11", "33", "13")


# ---------------------------------------------------------------------------------------------- #
# stress fields
# ---------------------------------------------------------------------------------------------- #
def tensor(sxx, szz, sxz):
    """Stack components into symmetric tensors (..., 2, 2) in (x, z) order."""
    sxx, szz, sxz = np.broadcast_arrays(*(np.asarray(v, float) for v in (sxx, szz, sxz)))
    return np.stack([np.stack([sxx, sxz], -1), np.stack([sxz, szz], -1)], -2)


def gravity_stress(depth, gamma, K0):
    """At-rest gravity stresses (σ_xx, σ_zz, σ_xz) = (K₀ γ z', γ z', 0); zero above the surface."""
    zp = np.clip(np.asarray(depth, float), 0.0, None)
    szz = gamma * zp
    return K0 * szz, szz, np.zeros_like(szz)


def strip_load_stress(x, depth, p, a, x0=0.0):
    """Uniform strip load p on |x − x₀| < a on the surface of an elastic half-space, in the data's
    frame (x, h) with h pointing UP (the run files, ensemble.nc and the analysis).

    θ₁ = atan((x − x₀ + a)/z'), θ₂ = atan((x − x₀ − a)/z'), α = θ₁ − θ₂, z' = depth below the loaded
    surface:

        σ_xx = (p/π)[α − sin θ₁ cos θ₁ + sin θ₂ cos θ₂],
        σ_zz = (p/π)[α + sin θ₁ cos θ₁ − sin θ₂ cos θ₂]   (σ_hh, vertical),
        σ_xz = −(p/π)[sin² θ₁ − sin² θ₂]                  (σ_xh: negative right of the footing).

    The textbook shear (p/π)[sin² θ₁ − sin² θ₂] is written in (x, z') axes with the depth pointing
    down; flipping the vertical axis flips the sign of the mixed component, hence the minus here
    (docs/science.md, "Continuum solution"). With it the field satisfies equilibrium in (x, h):
    ∂σ_xx/∂x + ∂σ_xh/∂h = 0, ∂σ_xh/∂x + ∂σ_hh/∂h = 0 (tests/test_continuum.py). Returns
    (σ_xx, σ_zz, σ_xz); points at or above the surface (z' ≤ 0) get the limit just below it (zero
    outside the strip, p under it)."""
    xr = np.asarray(x, float) - x0
    zp = np.clip(np.asarray(depth, float), 1e-300, None)
    t1 = np.arctan((xr + a) / zp)
    t2 = np.arctan((xr - a) / zp)
    alpha = t1 - t2
    sc = np.sin(t1) * np.cos(t1) - np.sin(t2) * np.cos(t2)
    k = p / np.pi
    return k * (alpha - sc), k * (alpha + sc), -k * (np.sin(t1) ** 2 - np.sin(t2) ** 2)


# ---------------------------------------------------------------------------------------------- #
# principal axes
# ---------------------------------------------------------------------------------------------- #
def symmetrise(T):
    T = np.asarray(T, float)
    return 0.5 * (T + np.swapaxes(T, -1, -2))


def rotation_angle(T):
    """θ of the principal frame (module docstring) of the symmetrised tensor(s) T."""
    S = symmetrise(T)
    return 0.5 * np.arctan2(-2.0 * S[..., 0, 1], S[..., 1, 1] - S[..., 0, 0])


def principal_stresses(T):
    """(σ₁, σ₃, θ): major and minor principal stresses and the rotation angle of the frame."""
    S = symmetrise(T)
    centre = 0.5 * (S[..., 0, 0] + S[..., 1, 1])
    radius = np.hypot(0.5 * (S[..., 0, 0] - S[..., 1, 1]), S[..., 0, 1])
    return centre + radius, centre - radius, rotation_angle(S)


def shear_ratio(s1, s3):
    """s = (σ₁ − σ₃)/(σ₁ + σ₃)."""
    return (np.asarray(s1) - s3) / (np.asarray(s1) + s3)


def rotate(T, theta):
    """Components (T₁₁, T₃₃, T₁₃) of the symmetrised tensor(s) T in the frame rotated by θ."""
    S = symmetrise(T)
    c, s = np.cos(theta), np.sin(theta)
    xx, zz, xz = S[..., 0, 0], S[..., 1, 1], S[..., 0, 1]
    t33 = c * c * xx + s * s * zz + 2 * c * s * xz
    t11 = s * s * xx + c * c * zz - 2 * c * s * xz
    t13 = c * s * (zz - xx) + (c * c - s * s) * xz
    return t11, t33, t13


def components(T, theta):
    """Dict of the six analysed components of T: xx, zz, xz (x–z axes; xz = T[0, 1], not
    symmetrised) and 11, 33, 13 in the frame rotated by θ (symmetrised)."""
    T = np.asarray(T, float)
    t11, t33, t13 = rotate(T, theta)
    return {"xx": T[..., 0, 0], "zz": T[..., 1, 1], "xz": T[..., 0, 1], "11": t11, "33": t33, "13": t13}


# ---------------------------------------------------------------------------------------------- #
# the box is large enough
# ---------------------------------------------------------------------------------------------- #
def boundary_load_ratio(L, H, p, a, x0=0.0, n=401):
    """Largest |load stress component| / p on the side walls (x = ±L/2, 0 < z' ≤ H) and on the floor
    (z' = H, |x| ≤ L/2) of a box of width L filled to height H. The study asks for < 0.05."""
    if not p:
        return {"walls": 0.0, "floor": 0.0, "max": 0.0, "limit": 0.05, "ok": True}
    zp = np.linspace(H / n, H, n)
    xs = np.linspace(-L / 2, L / 2, n)
    walls = max(np.max(np.abs(strip_load_stress(side, zp, p, a, x0))) for side in (-L / 2, L / 2))
    floor = np.max(np.abs(strip_load_stress(xs, np.full_like(xs, H), p, a, x0)))
    worst = max(walls, floor) / p
    return {
        "walls": float(walls / p),
        "floor": float(floor / p),
        "max": float(worst),
        "limit": 0.05,
        "ok": bool(worst < 0.05),
    }


# ---------------------------------------------------------------------------------------------- #
# the footing's regime: bearing capacity of a strip (rigid-plastic, not the elastic solution above)
# ---------------------------------------------------------------------------------------------- #
def bearing_capacity(gamma, width, phi_deg, depth=0.0):
    """Ultimate bearing pressure of a rough strip footing of width B on a cohesionless half-space of
    unit weight γ and friction angle φ, its base at depth D_f below the surface (Terzaghi's
    superposition with Prandtl–Reissner N_q and Vesić's N_γ):
        q_ult = γ D_f N_q + ½ γ B N_γ,  N_q = e^{π tan φ} tan²(π/4 + φ/2),  N_γ = 2 (N_q + 1) tan φ.
    A surface load p above q_ult(D_f = 0) cannot be carried without the footing sinking: the
    packing fails in shear under it (bearing failure), and the settlement is plastic, not elastic."""
    t = np.tan(np.radians(phi_deg))
    n_q = np.exp(np.pi * t) * np.tan(np.pi / 4 + np.radians(phi_deg) / 2) ** 2
    n_gamma = 2 * (n_q + 1) * t
    return gamma * depth * n_q + 0.5 * gamma * width * n_gamma


# ---------------------------------------------------------------------------------------------- #
# expected extensive stress: one continuum per packing
# ---------------------------------------------------------------------------------------------- #
PARAMETERS = ("H", "gamma", "K0", "p", "x0", "h_base")
LOAD_LEVELS = ("surface", "base")


def packing_tensors(x, h, params, a=0.0, load_level="surface"):
    """The continuum stress tensor (n, 2, 2) (Pa) at (x, h) of each of n packings, each evaluated
    with that packing's own parameters (no Monte Carlo: the joint spread of the parameters between
    packings is carried by the packings themselves).

    params: dict of arrays (n,) over PARAMETERS: H, gamma, K0 (the packing's gravity fit); Case 2
    also p (= |footing force| / 2a), x0 (footing centre) and h_base (footing base height); p absent
    or NaN means no load (Case 1). load_level: "surface" puts the strip load at that packing's free
    surface H (the study), "base" at its footing base h_base. A packing with a NaN parameter that
    the evaluation needs gets a NaN tensor."""
    if load_level not in LOAD_LEVELS:
        raise ValueError(f"load_level must be one of {LOAD_LEVELS}, not {load_level!r}")
    H = np.atleast_1d(np.asarray(params["H"], float))
    n = H.shape[0]

    def get(key, default):
        v = params.get(key)
        return np.full(n, default) if v is None else np.broadcast_to(np.asarray(v, float), (n,)).copy()

    gamma, K0 = get("gamma", np.nan), get("K0", np.nan)
    p, x0, h_base = get("p", np.nan), get("x0", np.nan), get("h_base", np.nan)
    loaded = np.isfinite(p) & (p != 0)
    level = H if load_level == "surface" else h_base
    sxx, szz, sxz = gravity_stress(H - h, gamma, K0)
    # h above the surface: gravity_stress clips to zero; a NaN H must stay NaN
    bad = ~(np.isfinite(H) & np.isfinite(gamma) & np.isfinite(K0))
    if np.any(loaded):
        lxx, lzz, lxz = strip_load_stress(
            x, np.where(loaded, level, 1.0) - h, np.where(loaded, p, 0.0), a, np.where(np.isfinite(x0), x0, 0.0)
        )
        sxx, szz, sxz = (
            sxx + np.where(loaded, lxx, 0.0),
            szz + np.where(loaded, lzz, 0.0),
            sxz + np.where(loaded, lxz, 0.0),
        )
        bad |= loaded & ~(np.isfinite(level) & np.isfinite(x0))
    T = tensor(sxx, szz, sxz)
    T[bad] = np.nan
    return T


def expected_summary(E, level=0.95, theta=None):
    """Expected values from the per-sample continuum tensors E (n, 2, 2) (extensive, J/m; one per
    sample, i.e. the continuum of the packing that sample comes from, reflected for a mirror sample).

    The fixed frame: θ (if given) or θ̄, the principal frame of the expected ensemble mean Ē = mean E.
    Every component (xx, zz, xz, 11, 33, 13; the principal ones in that frame) gets
      * "expected": the expected ensemble mean (mean over the samples' packings of their expected
        value) and "expected_se" its standard error (sd/√n over packings);
      * "interval": the central `level` range of one packing's expected value (quantiles over the
        packings), "sd" its spread.
    θ, σ₁, σ₃ and s: "expected" of Ē, "interval" over the packings' own values. Returns (summary,
    per-sample components {c: (n,)} in the frame, the frame θ). NaN tensors are left out."""
    E = np.asarray(E, float)
    good = np.all(np.isfinite(E), axis=(-2, -1))
    Eg = E[good]
    n = len(Eg)
    if n == 0:
        nan = {
            "expected": float("nan"),
            "expected_se": float("nan"),
            "interval": [float("nan")] * 2,
            "sd": float("nan"),
            "n": 0,
        }
        keys = ("theta", "sigma1", "sigma3", "s") + COMPONENTS_XZ + COMPONENTS_PRINCIPAL
        empty = {c: np.full(len(E), np.nan) for c in COMPONENTS_XZ + COMPONENTS_PRINCIPAL}
        return {k: dict(nan) for k in keys}, empty, float("nan")
    Ebar = Eg.mean(axis=0)
    s1, s3, th_bar = principal_stresses(Ebar)
    frame = float(th_bar if theta is None else theta)
    d1, d3, dth = principal_stresses(Eg)
    dth = frame + (dth - frame + np.pi / 2) % np.pi - np.pi / 2  # θ is defined modulo π
    q = [(1 - level) / 2, (1 + level) / 2]

    def entry(central, values):
        sd = float(np.std(values, ddof=1)) if n > 1 else 0.0
        return {
            "expected": float(central),
            "expected_se": sd / np.sqrt(n),
            "interval": [float(v) for v in np.quantile(values, q)],
            "sd": sd,
            "n": int(n),
        }

    comps_all = components(E, frame)
    out = {
        "theta": entry(th_bar, dth),
        "sigma1": entry(s1, d1),
        "sigma3": entry(s3, d3),
        "s": entry(shear_ratio(s1, s3), shear_ratio(d1, d3)),
    }
    for c, v in comps_all.items():
        out[c] = entry(np.mean(v[good]), v[good])
    return out, comps_all, frame
