"""Sample the YADE state: cheap checks during a stage, full per-grain measurement at the end."""

import math

import numpy as np

from yade import O, utils


def _radius(scene, body_id):
    return scene.radius.get(body_id)


def sample(scene):
    """Unbalanced force, kinetic energy (and its ratio to W·D), centre extent, max overlap/radius."""
    xs, zs = [], []
    for i in scene.grain_ids:
        p = O.bodies[i].state.pos
        xs.append(p[0])
        zs.append(p[2])
    worst = 0.0
    for inter in O.interactions:
        if inter.isReal:
            radii = [r for r in (_radius(scene, inter.id1), _radius(scene, inter.id2)) if r]
            worst = max(worst, inter.geom.penetrationDepth / min(radii))
    ke = utils.kineticEnergy()
    if not O.interactions.countReal():
        uf = math.inf
    elif getattr(scene.footing, "dynamic", False):
        uf = grain_unbalanced_force(scene)
    else:
        uf = utils.unbalancedForce()
    return {
        "unbalanced_force": uf,
        "kinetic_energy": ke,
        "ke_ratio": ke / scene.ke_scale,
        "extent": (min(xs), max(xs), min(zs), max(zs)),
        "max_overlap_ratio": worst,
    }


def grain_unbalanced_force(scene):
    """utils.unbalancedForce() over the grains only: mean |F + m g| of the grains / mean contact
    force. YADE's own counts every dynamic body, and a free footing (approach "load") is dynamic with
    its horizontal reaction held by a blocked DOF, which it would count as unbalanced for ever."""
    g = scene.cfg["gravity"]
    total = 0.0
    for i in scene.grain_ids:
        f, m = O.forces.f(i), O.bodies[i].state.mass
        total += math.sqrt(f[0] ** 2 + f[1] ** 2 + (f[2] - m * g) ** 2)
    contact = [(i.phys.normalForce + i.phys.shearForce).norm() for i in O.interactions if i.isReal]
    return (total / len(scene.grain_ids)) / (sum(contact) / len(contact))


def final(scene):
    """Per-grain arrays, the contact arrays (FORMAT.md) and the boundary sums for meta. Not YADE's bodyStressTensors():
    it divides by a 3D sphere volume and gives no per-contact boundary sums or counts; the same
    contact loop here gives all three (tests/test_measure_yade.py checks it against YADE's own)."""
    index = {b: k for k, b in enumerate(scene.grain_ids)}
    n = len(index)
    pos = np.array([[O.bodies[i].state.pos[0], O.bodies[i].state.pos[2]] for i in scene.grain_ids])
    vel = np.array([[O.bodies[i].state.vel[0], O.bodies[i].state.vel[2]] for i in scene.grain_ids])
    raw = np.zeros((n, 2, 2))
    contacts = np.zeros(n, dtype=np.int32)
    names = {v: k for k, v in scene.boundary_ids.items()}
    floor_grains = getattr(scene, "floor_grains", None)  # absent on a hand-made scene (tests)
    names.update({i: "floor" for i in (floor_grains or {}).get("id", [])})  # a rough floor's disks are floor
    reactions = {name: np.zeros(2) for name in scene.boundary_ids}
    moments = {name: np.zeros((2, 2)) for name in scene.boundary_ids}
    tangents, pairs, points, normal, shear = [], [], [], [], []
    for inter in O.interactions:
        if not inter.isReal:
            continue
        cp = np.array([inter.geom.contactPoint[0], inter.geom.contactPoint[2]])
        fn, fs = inter.phys.normalForce, inter.phys.shearForce  # forces on id2; −f on id1
        f2 = np.array([fn[0] + fs[0], fn[2] + fs[2]])
        tangents.append(inter.phys.tangensOfFrictionAngle)
        pairs.append((inter.id1, inter.id2))
        points.append(cp)
        normal.append((fn[0], fn[2]))
        shear.append((fs[0], fs[2]))
        for body, force in ((inter.id1, -f2), (inter.id2, f2)):
            if body in index:
                k = index[body]
                raw[k] += np.outer(cp - pos[k], force)
                contacts[k] += 1
            else:
                reactions[names[body]] += force
                moments[names[body]] += np.outer(cp, force)
    friction = [math.degrees(math.atan(t)) for t in tangents] or [float("nan")]
    arrays = {
        "id": np.array(scene.grain_ids),
        "x": pos[:, 0],
        "h": pos[:, 1],
        "r": np.array([scene.radius[i] for i in scene.grain_ids]),
        "stress": -raw,
        "n_contacts": contacts,
        "velocity": vel,
        "contact_id": np.array(pairs, dtype=np.int64).reshape(-1, 2),
        "contact_point": np.array(points, dtype=np.float64).reshape(-1, 2),
        "contact_normal_force": np.array(normal, dtype=np.float64).reshape(-1, 2),
        "contact_shear_force": np.array(shear, dtype=np.float64).reshape(-1, 2),
    }
    sums = {
        "reactions": {k: v.tolist() for k, v in reactions.items()},
        "boundary_moments": {k: v.tolist() for k, v in moments.items()},
        "friction_deg": max(friction),
        "friction_deg_range": [min(friction), max(friction)],
    }
    return arrays, sums
