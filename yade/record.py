"""What a finished scene writes: the pre-load state (Case 2) and the run file (FORMAT.md)."""

import platform
import time

import box_floor
import measure
import numpy as np
import runfile
import stages
import yade.config

from yade import O


def preload(scene):
    """(per-grain arrays, meta entry) of the packing at rest before the load (FORMAT.md)."""
    state = measure.sample(scene)
    arrays, sums = measure.final(scene)
    meta = {
        "unbalanced_force": state["unbalanced_force"],
        "kinetic_energy": state["kinetic_energy"],
        "max_overlap_ratio": state["max_overlap_ratio"],
        "iter": O.iter,
        "time": O.time,
        **sums,
    }
    return {k: arrays[k] for k in runfile.PRELOAD_ARRAYS}, meta


def write(scene, raw, out, preload=None, extra=None):
    """Measure the final state and write the run file; `extra` entries are added to meta."""
    cfg = scene.cfg
    state = measure.sample(scene)
    stages.progress(scene, scene.records[-1]["name"], state, force=True)
    arrays, sums = measure.final(scene)
    scene.timing["total"] = {"wall_s": time.perf_counter() - scene.wall0, "cpu_s": time.process_time() - scene.cpu0}
    meta = {
        "status": "ok",
        "seed": scene.seed,
        "scene": cfg["name"],
        "config_hash": runfile.config_hash(raw),
        "yade_version": yade.config.version,
        "python_version": platform.python_version(),
        "numpy_version": np.__version__,
        "machine": runfile.machine(),
        "n_particles": len(scene.grain_ids),
        "box": {"x_min": -cfg["box_width"] / 2, "x_max": cfg["box_width"] / 2, "floor_h": 0.0},
        "boundary_ids": scene.boundary_ids,
        **box_floor.meta_entry(scene.cfg, scene.floor_grains),
        "dt": scene.dt,
        "stages": scene.records,
        "engines": scene.engine_names,
        "functors": scene.functor_names,
        "cloud_height": scene.cloud_height,
        "unbalanced_force": state["unbalanced_force"],
        "kinetic_energy": state["kinetic_energy"],
        "total_weight": scene.weight,
        "max_overlap_ratio": state["max_overlap_ratio"],
        "timing": scene.timing,
        **sums,
        **(extra or {}),
    }
    pre_arrays = None
    if scene.footing is not None:
        meta["footing"] = scene.footing.summary()
    if preload is not None:
        pre_arrays, meta["preload"] = preload
    if getattr(scene, "snapshots", None) is not None:  # the snapshot file first: a run file on disk has its frames
        scene.snapshots.close()
    runfile.write_run(out, meta, preload=pre_arrays, **arrays)
    print(f"[scene] wrote {out} in {scene.timing['total']['wall_s']:.1f}s wall, {O.iter} iterations", flush=True)
