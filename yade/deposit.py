"""A deposited packing saved for its footing stages: Case 2 scenes whose deposition is the same
(scene_config.deposition_identity) load one saved packing per seed instead of each depositing its
own, so protocols are compared on identical packings and the deposition is paid once.

The file is YADE's own O.save (bodies, contacts with their forces, materials, engines, dt, time),
and the scene's Python state rides in O.tags["scene_state"] as JSON (floats round-trip exactly):
what the later stages read of the RunState (stages.py), the deposition's records and timing, and the pre-load
record (record.preload) that the run file carries. Two continuations of one saved file are
bit-identical (yade/PROTOCOL.md, Stages); the file is written atomically through a temporary named after it
(.<name>.tmp-<pid>.yade.gz: runfile's temporary name, plus the ending by which YADE picks the
format), which the next writer of the same deposit removes if a kill left it."""

import gzip
import json
import os
import time

import deposit_checks
import measure
import numpy as np
import runfile
import scene_config
import stages
import yade.config
from yade.wrapper import InsertionSortCollider, InteractionLoop, NewtonIntegrator

from yade import O

STATE_TAG = "scene_state"
FORMAT = 1
# RunState attributes the stages after the deposition read, saved as they are
SCALARS = ("weight", "ke_scale", "energy_input", "cloud_height", "ceiling", "dt", "settle_switch_iter")


def identity_hash(raw):
    """sha256 of the scene config's deposition identity (what the deposit depends on)."""
    return runfile.config_hash(scene_config.deposition_identity(raw))


def save(scene, raw, path, preload):
    arrays, meta = preload
    state = {
        "format": FORMAT,
        "yade_version": yade.config.version,  # its writer: format, YADE and machine (read_state checks)
        "seed": scene.seed,
        "deposition_hash": identity_hash(raw),
        "machine": runfile.machine(),
        "records": scene.records,
        "timing": scene.timing,
        "cpu_s": time.process_time() - scene.cpu0,
        "wall_s": time.perf_counter() - scene.wall0,
        "grain_ids": scene.grain_ids,
        "radius": [scene.radius[i] for i in scene.grain_ids],
        "boundary_ids": scene.boundary_ids,
        "floor_grains": scene.floor_grains,
        "engine_names": scene.engine_names,
        "functor_names": scene.functor_names,
        "scalars": {k: getattr(scene, k) for k in SCALARS},
        "preload_meta": meta,
        "preload_arrays": {k: np.asarray(v).tolist() for k, v in arrays.items()},
    }
    O.tags[STATE_TAG] = json.dumps(state)
    suffix = ".yade.gz"
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):  # YADE's O.save into a missing folder hangs (2023.02a), not raises
        raise FileNotFoundError(f"deposit file {path}: its folder {folder} does not exist")
    if not str(path).endswith(suffix):
        raise ValueError(f"deposit file {path}: must end with {suffix} (YADE picks the format by the name)")
    # O.save(tmp) into a full disk hangs (2023.02a), like into a missing folder: the same bytes (YADE's
    # binary archive, gzip) are written by Python, whose write raises on a full disk (atomic_path)
    with runfile.atomic_path(path, suffix) as tmp, open(tmp, "wb") as handle:
        handle.write(gzip.compress(O.sceneToString(), mtime=0))


class DepositMismatch(ValueError):
    """The deposit was made for another deposition or seed than the scene asks for."""


class DepositUnreadable(DepositMismatch):
    """The deposit file is truncated or corrupt (its path and the reason in the message)."""


class DepositForeign(DepositMismatch):
    """The deposit was written in another deposit format or by another YADE version."""


def read_state(path):
    """O.load the deposit and return its saved state, refusing a file that is not a whole deposit
    (DepositUnreadable) or one from another writer (DepositForeign); one from another machine is
    accepted and said so."""
    problem = deposit_checks.unreadable(path)
    if problem is None:
        try:
            O.load(path)
            state = json.loads(O.tags[STATE_TAG])
        except RuntimeError as err:  # YADE's own: "gzip error: iostream error", a broken archive
            problem = f"YADE cannot load it ({err})"
        except (KeyError, ValueError) as err:
            problem = f"its saved state O.tags[{STATE_TAG!r}] is missing or not JSON ({err})"
    if problem is not None:
        raise DepositUnreadable(f"deposit {path}: {deposit_checks.UNREADABLE}: {problem}")
    problem = deposit_checks.writer_problem(state, FORMAT, yade.config.version)
    if problem is not None:
        raise DepositForeign(f"deposit {path}: {problem}")
    note = deposit_checks.machine_note(state.get("machine"), runfile.machine())
    if note is not None:
        print(f"[scene] deposit {path}: {note}", flush=True)
    return state


def load(path, cfg, raw, seed):
    """(scene, preload) from a deposit made by `save` for this scene's deposition and seed."""
    state = read_state(path)
    want = identity_hash(raw)
    if state["deposition_hash"] != want or state["seed"] != seed:
        raise DepositMismatch(
            f"deposit {path}: made for deposition {state['deposition_hash'][:12]} seed {state['seed']}, "
            f"the scene asks for deposition {want[:12]} seed {seed}"
        )
    scene = stages.RunState(cfg, seed)
    scene.records, scene.timing = state["records"], state["timing"]
    scene.deposit_machine = state.get("machine")  # None: saved before 0.12 recorded it
    scene.grain_ids = state["grain_ids"]
    scene.radius = dict(zip(scene.grain_ids, state["radius"], strict=True))
    scene.boundary_ids = state["boundary_ids"]
    scene.floor_grains = state.get("floor_grains", scene.floor_grains)  # absent: saved before the rough floor (flat)
    scene.engine_names, scene.functor_names = state["engine_names"], state["functor_names"]
    for key, value in state["scalars"].items():
        setattr(scene, key, value)
    # the run's timing includes its deposition (timing.total of the run file)
    scene.cpu0 = time.process_time() - state["cpu_s"]
    scene.wall0 = time.perf_counter() - state["wall_s"]
    kinds = {InsertionSortCollider: "collider", InteractionLoop: "loop", NewtonIntegrator: "newton"}
    for engine in O.engines:
        for kind, attr in kinds.items():
            if isinstance(engine, kind):
                setattr(scene, attr, engine)
    arrays = {
        k: np.asarray(v, dtype={"n_contacts": np.int32, "contact_id": np.int64}.get(k, np.float64))
        for k, v in state["preload_arrays"].items()
    }
    missing = [k for k in runfile.PRELOAD_ARRAYS if k not in arrays]
    # A deposit saved before run-file format 3 has no velocities and contacts in its pre-load
    # record; its saved state is the pre-load packing itself, so they are measured on it.
    if missing:
        fresh, _ = measure.final(scene)
        if not all(np.array_equal(fresh[k], arrays[k]) for k in ("x", "h", "stress")):
            raise DepositMismatch(f"deposit {path}: its saved state is not the pre-load packing it records")
        arrays.update({k: fresh[k] for k in missing})
        print(f"[scene] deposit {path}: measured {missing} on the saved pre-load state (older deposit)", flush=True)
    return scene, (arrays, state["preload_meta"])
