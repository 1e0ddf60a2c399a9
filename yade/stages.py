"""Build the box and the disks, assemble the engines from the scene's stages, run the stages."""

import math
import time

import box_floor
import disks
import guards
import measure
import scene_config
from yade.wrapper import (
    Bo1_Box_Aabb,
    Bo1_Sphere_Aabb,
    Bo1_Wall_Aabb,
    ForceResetter,
    FrictMat,
    Ig2_Box_Sphere_ScGeom,
    Ig2_Sphere_Sphere_ScGeom,
    Ig2_Wall_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_FrictMat_FrictMat_FrictPhys,
    Law2_ScGeom_FrictPhys_CundallStrack,
    NewtonIntegrator,
)

from yade import O, utils

STIFFEN_RATIO = 2.0  # largest stiffness step of `stiffen` (a contact's force jumps by at most ×2)


class RunState:
    """One run's state in YADE, what its stages share: config, body ids, scales, per-stage records.
    Every stage takes it as `scene` (the YADE scene it runs; the scene's config model is the analysis
    package's granular.scene.Scene, a different thing)."""

    def __init__(self, cfg, seed):
        self.cfg, self.seed = cfg, seed
        early = "switch_ke_ratio" in cfg.get("loading", {})
        soft = ["stiffen"] if cfg["deposition"]["stiffness_factor"] < 1 else []
        if "loading" not in cfg:
            self.stage_names = ["deposition"] + soft
        else:  # order as in scene.run
            load = cfg["loading"]
            after = load.get("after_first_reach") if scene_config.until_force(load.get("approach")) else None
            relax = {"rest": ["relax"], "hold": ["hold"]}.get(after, [])
            self.stage_names = ["deposition"] + soft + ["friction_switch"] + (["settle"] if early else [])
            self.stage_names += ["footing"] + relax
        self.records, self.timing, self.footing = [], {}, None
        self.last_print = time.perf_counter()
        self.start = self.wall0 = self.last_print
        self.cpu0 = time.process_time()
        self.cpu_start = self.cpu0  # this process's start (cpu0, wall0 include a loaded deposit's time)
        # set by build(): bodies, scales and the engines the stages adjust
        self.boundary_ids, self.grain_ids, self.radius = {}, [], {}
        self.floor_grains = {"id": [], "x": [], "h": [], "r": []}  # the rough floor's fixed disks (box_floor.py)
        self.weight = self.ke_scale = self.energy_input = self.cloud_height = self.ceiling = None
        self.dt = None  # at E: every stage after the deposition (and `stiffen`)
        self.collider = self.loop = self.newton = None
        self.engine_names, self.functor_names = [], []
        self.settle_switch_iter = None  # set by deposition(): the step of its damping switch
        self.stage_iter0 = 0  # O.iter at the start of the running stage (run_stage)


def build(scene):
    cfg = scene.cfg
    x, z, r, height = disks.cloud(cfg, scene.seed)
    lift = box_floor.start_lift(cfg)  # 0 on the flat floor: the start above a rough floor's row
    z, height = z + lift, height + lift
    phi0 = math.radians(cfg["deposition"]["friction_deg"])
    young = cfg["young_modulus"] * cfg["deposition"]["stiffness_factor"]  # E·f until `stiffen`
    mat = dict(young=young, poisson=cfg["stiffness_ratio"], density=cfg["density"], frictionAngle=phi0)
    grain_mat = O.materials.append(FrictMat(label="grains", **mat))
    wall_mat = O.materials.append(FrictMat(label="walls", **mat))
    half = cfg["box_width"] / 2
    scene.boundary_ids = {
        "floor": O.bodies.append(utils.wall((0, 0, 0), axis=2, material=wall_mat)),
        "left_wall": O.bodies.append(utils.wall((-half, 0, 0), axis=0, material=wall_mat)),
        "right_wall": O.bodies.append(utils.wall((half, 0, 0), axis=0, material=wall_mat)),
    }
    if box_floor.is_rough(cfg):
        add_floor_grains(scene, wall_mat)
    scene.grain_ids, scene.radius = [], {}
    for xi, zi, ri in zip(x, z, r, strict=True):
        body = utils.sphere((float(xi), 0, float(zi)), float(ri), material=grain_mat)
        disks.set_disk_mass(body, float(ri), cfg["density"])
        bid = O.bodies.append(body)
        scene.grain_ids.append(bid)
        scene.radius[bid] = float(ri)
    masses = cfg["density"] * math.pi * r**2
    scene.weight = float(masses.sum() * cfg["gravity"])
    scene.ke_scale = scene.weight * cfg["mean_diameter"]
    scene.energy_input = float((masses * cfg["gravity"] * z).sum())
    scene.cloud_height = float(height)
    scene.ceiling = 2 * height + cfg["mean_diameter"]
    O.dt = disks.time_step(cfg, r, young)  # dt ∝ 1/√E in both modes, so at E:
    scene.dt = O.dt * math.sqrt(cfg["deposition"]["stiffness_factor"])  # every later stage
    O.engines = engines(scene)
    scene.engine_names = [type(e).__name__ + (f":{e.label}" if e.label else "") for e in O.engines]
    scene.functor_names = [
        type(f).__name__ for f in scene.collider.boundDispatcher.functors + scene.loop.geomDispatcher.functors
    ]


def add_floor_grains(scene, material):
    """The rough floor's row of fixed disks (box_floor.rough_row): boundary bodies, not grains."""
    fx, fh, fr = box_floor.rough_row(scene.cfg, scene.seed)
    ids = [
        O.bodies.append(utils.sphere((float(xi), 0, float(hi)), float(ri), material=material, fixed=True))
        for xi, hi, ri in zip(fx, fh, fr, strict=True)
    ]
    scene.floor_grains = {"id": ids, "x": fx.tolist(), "h": fh.tolist(), "r": fr.tolist()}


def floor_body_ids(scene):
    """Every body of the floor: the wall and, on a rough floor, its fixed disks."""
    return [scene.boundary_ids["floor"]] + list(scene.floor_grains["id"])


def engines(scene):
    """Engine list from the stages: box functors only where a footing is built (its servo is
    Python run after every step of the footing stage, see footing.py)."""
    footing = "footing" in scene.stage_names
    bounds = [Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()] + ([Bo1_Box_Aabb()] if footing else [])
    geoms = [Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()] + ([Ig2_Box_Sphere_ScGeom()] if footing else [])
    cfg = scene.cfg
    scene.collider = InsertionSortCollider(bounds)
    scene.loop = InteractionLoop(geoms, [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()])
    scene.newton = NewtonIntegrator(
        gravity=(0, 0, -cfg["gravity"]),
        damping=cfg["deposition"]["damping"],
        dampGravity=cfg["deposition"]["damp_gravity"],
        label="newton",
    )
    return [ForceResetter(), scene.collider, scene.loop, scene.newton]


def run_stage(scene, name, max_time, done, each_step=None, on_check=None):
    """Step until done(state) at a check (every check_interval steps); guards at every check.
    The cap is simulated time (max_time s), not steps, so stiffer grains (smaller dt) get the same
    physical time to come to rest. Driven by O.step() (O.run(n, True) sleeps ~20 ms per call here);
    each_step() after every step, on_check(state) after the guards at every check. An each_step()
    that returns True ends the stage at that very step (the guards still run on its state), not at
    the next check: the footing approach "until_force" stops at the first step that reaches 2a·p."""
    interval = scene.cfg["equilibrium"]["check_interval"]
    wall0, cpu0, it0, t0 = time.perf_counter(), time.process_time(), O.iter, O.time
    scene.stage_iter0 = it0
    cap_steps = max(1, math.ceil(max_time / O.dt))
    while True:
        stop = False
        for _ in range(min(interval, it0 + cap_steps - O.iter)):
            O.step()
            if each_step is not None and each_step():
                stop = True
                break
        state = measure.sample(scene)
        guards.check(scene, state, name)
        progress(scene, name, state)
        if stop:
            break
        if on_check is not None:
            on_check(state)
        if done(state):
            break
        if O.iter - it0 >= cap_steps:
            raise guards.not_converged(name, O.iter - it0, O.time - t0, state)
    progress(scene, name, state, force=True)  # the stage's last line: its step count, for the watcher
    finish_stage(scene, name, state, O.iter - it0, O.time - t0, wall0, cpu0)
    return state


def finish_stage(scene, name, state, iterations, sim_time, wall0, cpu0):
    scene.records.append(
        {
            "name": name,
            "iterations": iterations,
            "sim_time": sim_time,
            "dt": O.dt,
            "unbalanced_force": state["unbalanced_force"],
            "kinetic_energy": state["kinetic_energy"],
        }
    )
    scene.timing[name] = {"wall_s": time.perf_counter() - wall0, "cpu_s": time.process_time() - cpu0}


def progress(scene, stage, state, force=False):
    """One [progress] line (every progress_interval_s, and at the end of each stage): the stage, its
    own step count stage_iter (O.iter carries over from a loaded deposit), the state, and the wall and
    CPU time of this process (granular.io.progress estimates the time left from them)."""
    now = time.perf_counter()
    if force or now - scene.last_print >= scene.cfg["progress_interval_s"]:
        scene.last_print = now
        print(
            f"[progress] stage={stage} iter={O.iter} stage_iter={O.iter - scene.stage_iter0} t_sim={O.time:.4f}s "
            f"unbalanced={state['unbalanced_force']:.3e} ke={state['kinetic_energy']:.3e}J/m "
            f"ke_ratio={state['ke_ratio']:.3e} wall={now - scene.start:.1f}s "
            f"cpu={time.process_time() - scene.cpu_start:.1f}s"
            + (scene.footing.describe() if scene.footing is not None else ""),
            flush=True,
        )


def at_rest(scene, state):
    eq = scene.cfg["equilibrium"]
    return state["unbalanced_force"] < eq["unbalanced_force"] and state["ke_ratio"] < eq["kinetic_energy"]


def deposition(scene):
    """Damping `damping` while the cloud falls; once the kinetic energy has dropped below
    `settle_ke_fraction` × its running peak (the column has landed), `settle_damping` until rest.
    Case 2 with `loading.switch_ke_ratio`: the stage ends early, once the column has landed and
    KE/(W·D) is below that ratio (the slow frictionless creep that follows is cut short by the
    friction switch; `settle` then brings the frictional packing to rest). Returns True if it
    ended early."""
    dep = scene.cfg["deposition"]
    peak = {"ke": 0.0, "switched": dep["settle_damping"] == dep["damping"]}
    early = scene.cfg.get("loading", {}).get("switch_ke_ratio")

    def landed(state):
        return peak["ke"] > 0 and state["kinetic_energy"] < dep["settle_ke_fraction"] * peak["ke"]

    def done(state):
        if at_rest(scene, state):
            return True
        return early is not None and landed(state) and state["ke_ratio"] < early

    def schedule(state):
        peak["ke"] = max(peak["ke"], state["kinetic_energy"])
        if not peak["switched"] and landed(state):
            scene.newton.damping = dep["settle_damping"]
            peak["switched"] = True
            scene.settle_switch_iter = O.iter
            print(
                f"[scene] deposition: damping {dep['damping']} -> {dep['settle_damping']} at iter {O.iter}", flush=True
            )

    state = run_stage(scene, "deposition", dep["max_time"], done, on_check=schedule)
    return not at_rest(scene, state)


def stiffen(scene, to_rest=True):
    """After a deposition at E·f (`deposition.stiffness_factor` f < 1, dt larger by 1/√f): every
    material and every contact's k_n, k_s back to E in geometric levels of at most ×2
    (STIFFEN_RATIO), one check interval each, dt following 1/√k; then, if `to_rest`, at E until at
    rest. Run before the friction switch: a frictionless packing carries no self-stress, which
    a uniform stiffening would scale by 1/f. The overlaps shrink by f; the packing expands by
    ≈ (1 − f)·(σ/E)·H (tens of µm at the study's E)."""
    f = scene.cfg["deposition"]["stiffness_factor"]
    levels = max(1, math.ceil(math.log(1 / f) / math.log(STIFFEN_RATIO)))
    ratio = (1 / f) ** (1 / levels)
    level = {"n": 0, "settled": False}  # settled: the last level has run one interval

    def raise_level(state):
        if level["n"] == levels:
            level["settled"] = True
            return
        level["n"] += 1
        last = level["n"] == levels
        for mat in O.materials:
            mat.young = scene.cfg["young_modulus"] if last else mat.young * ratio
        for inter in O.interactions:
            if inter.isReal:
                inter.phys.kn *= ratio
                inter.phys.ks *= ratio
        O.dt = scene.dt if last else O.dt / math.sqrt(ratio)

    def done(state):
        return level["settled"] and (not to_rest or at_rest(scene, state))

    raise_level(None)
    run_stage(scene, "stiffen", scene.cfg["deposition"]["max_time"], done, on_check=raise_level)


def settle(scene):
    """After an early friction switch: the frictional packing comes to rest (Case 2)."""
    run_stage(scene, "settle", scene.cfg["deposition"]["max_time"], lambda s: at_rest(scene, s))


def friction_switch(scene):
    """φ₁ on every material (grains, walls, footing-to-be) and every existing contact."""
    wall0, cpu0 = time.perf_counter(), time.process_time()
    phi1 = math.radians(scene.cfg["loading"]["friction_deg"])
    for mat in O.materials:
        mat.frictionAngle = phi1
    for inter in O.interactions:
        if inter.isReal:
            inter.phys.tangensOfFrictionAngle = math.tan(phi1)
    finish_stage(scene, "friction_switch", measure.sample(scene), 0, 0.0, wall0, cpu0)
