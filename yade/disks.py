"""The start packing (seeded radii and positions per `deposition.start`), the 2D disk mass convention
and the stable time step. The box, the materials and the engines are built by stages.py."""

import math

import drop_and_roll
import numpy as np


def radii(cfg, rng):
    """N radii uniform in (D ± ΔD)/2."""
    r_mean = cfg["mean_diameter"] / 2
    spread = cfg["diameter_spread"]
    return r_mean * (1 + spread * (2 * rng.random(cfg["n_particles"]) - 1))


def cloud(cfg, seed, max_attempts=20000):
    """Start packing per `deposition.start`: "drop" (drop-and-roll, stretched), "rsa" (random
    sequential addition) or "makecloud" (YADE's SpherePack.makeCloud filling
    [−L/2, L/2] × [0, cloud_height_factor · settled height], the plain protocol of bench/run_bench.py).
    Returns (x, z, r, top of the start)."""
    start = cfg["deposition"]["start"]
    if start == "makecloud":
        return _makecloud(cfg, seed)
    if start == "drop":
        return _dropped(cfg, seed)
    return _rsa_cloud(cfg, seed, max_attempts)


def _dropped(cfg, seed):
    """Drop-and-roll packing (drop_and_roll.py), heights × `drop_stretch` so that every contact
    opens a little and the grains land under gravity in YADE. Returns (x, z, r, top height)."""
    rng = np.random.default_rng(seed)
    r = radii(cfg, rng)
    x, z = drop_and_roll.deposit(r, cfg["box_width"], rng)
    z = z * cfg["deposition"]["drop_stretch"]
    return x, z, r, float((z + r).max())


def expected_disk_area(cfg):
    """Expected total disk area of the N radii uniform in (D ± ΔD)/2: N π r_mean² (1 + (ΔD/D)²/3).
    Also used by the workflow's config checks (src/granular/config_checks.py)."""
    r_mean = cfg["mean_diameter"] / 2
    return cfg["n_particles"] * math.pi * r_mean**2 * (1 + cfg["diameter_spread"] ** 2 / 3)


def _makecloud(cfg, seed):
    """Settled height estimated as the expected disk area / (L · settled_solid_fraction)."""
    from yade import pack

    dep, L, n = cfg["deposition"], cfg["box_width"], cfg["n_particles"]
    r_mean, spread = cfg["mean_diameter"] / 2, cfg["diameter_spread"]
    height = dep["cloud_height_factor"] * expected_disk_area(cfg) / (L * dep["settled_solid_fraction"])
    sp = pack.SpherePack()
    got = sp.makeCloud((-L / 2, 0, 0), (L / 2, 0, height), rMean=r_mean, rRelFuzz=spread, num=n, seed=seed)
    spheres = sp.toList()
    if len(spheres) < n:
        raise RuntimeError(f"makeCloud placed {got} of {n} disks in a {height:.4g} m cloud")
    x = np.array([c[0] for c, _ in spheres])
    z = np.array([c[2] for c, _ in spheres])
    r = np.array([rad for _, rad in spheres])
    return x, z, r, height


def _rsa_cloud(cfg, seed, max_attempts):
    """Random sequential addition in [−L/2, L/2] × [0, Hc] with Hc from the cloud solid fraction.
    Deterministic in (cfg, seed); if the cloud cannot be completed it is retried 5 % taller.
    Returns (x, z, r, Hc)."""
    rng = np.random.default_rng(seed)
    r = radii(cfg, rng)
    L = cfg["box_width"]
    height = np.sum(math.pi * r**2) / (L * cfg["deposition"]["cloud_solid_fraction"])
    while True:
        placed = _rsa(r, L, height, rng, max_attempts)
        if placed is not None:
            return placed[0], placed[1], r, height
        height *= 1.05


def _rsa(r, L, height, rng, max_attempts):
    cell = 2 * r.max()
    grid = {}
    xs, zs = np.empty(len(r)), np.empty(len(r))
    for i, ri in enumerate(r):
        for _ in range(max_attempts):
            x = -L / 2 + ri + (L - 2 * ri) * rng.random()
            z = ri + (height - 2 * ri) * rng.random()
            cx, cz = int((x + L / 2) / cell), int(z / cell)
            if all(
                (x - xs[j]) ** 2 + (z - zs[j]) ** 2 >= (ri + r[j]) ** 2
                for gx in (cx - 1, cx, cx + 1)
                for gz in (cz - 1, cz, cz + 1)
                for j in grid.get((gx, gz), ())
            ):
                break
        else:
            return None
        xs[i], zs[i] = x, z
        grid.setdefault((cx, cz), []).append(i)
    return xs, zs


def set_disk_mass(body, radius, density):
    """Unit-thickness disk: m = ρ π r², I = ½ m r² on all three axes (YADE's sphere mass is 3D)."""
    mass = density * math.pi * radius**2
    body.state.mass = mass
    inertia = 0.5 * mass * radius**2
    body.state.inertia = (inertia, inertia, inertia)
    body.state.blockedDOFs = "yXZ"


def time_step(cfg, r, young=None):
    """mode "safety": dt = safety · sqrt(m_min / k_max): k_max = E r_max · max(1, k_s/k_n) bounds every
    contact's stiffness (grain-grain 2E R1R2/(R1+R2), walls and footing E R in YADE); mode "pwave":
    pwave_factor · utils.PWaveTimeStep() (the plain protocol; needs the bodies in O.bodies).
    Both × the test-only factor. `young` (default E) for a deposition at softer grains."""
    ts = cfg["time_step"]
    if ts["mode"] == "pwave":
        from yade import utils

        return ts["pwave_factor"] * utils.PWaveTimeStep() * cfg["testing"]["dt_factor"]
    m_min = cfg["density"] * math.pi * r.min() ** 2
    k_max = (cfg["young_modulus"] if young is None else young) * r.max() * max(1.0, cfg["stiffness_ratio"])
    return cfg["time_step"]["safety_factor"] * math.sqrt(m_min / k_max) * cfg["testing"]["dt_factor"]
