"""Entry point: yade -n -x -j1 yade/scene.py <scene config .json> <seed> <output .npz>

Builds the scene's stages (deposition; Case 2 adds friction switch and footing) from the config,
runs them to static equilibrium and writes the run file of yade/FORMAT.md. Exit codes: 0 ok,
2 bad config/arguments, 3 guard tripped, 4 not converged."""
import os
import platform
import sys
import time

# yade execs this file with its own globals (__file__ is /usr/bin/yade): locate siblings by argv[0]
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))

import numpy as np  # noqa: E402
import yade.config  # noqa: E402
from yade import O  # noqa: E402

import footing  # noqa: E402
import guards  # noqa: E402
import measure  # noqa: E402
import runfile  # noqa: E402
import scene_config  # noqa: E402
import stages  # noqa: E402


def parse(argv):
    if len(argv) != 3:
        raise scene_config.ConfigError("arguments: expected <scene config .json> <seed> <output .npz>")
    cfg, raw = scene_config.load(argv[0])
    try:
        seed = int(argv[1])
    except ValueError:
        seed = -1
    if seed < 0:
        raise scene_config.ConfigError(f"seed: must be a non-negative integer, got {argv[1]!r}")
    return cfg, raw, seed, argv[2]


def run(cfg, raw, seed, out):
    scene = stages.Scene(cfg, seed)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    stages.build(scene)
    print(f"[scene] {cfg['name']} seed={seed} N={len(scene.grain_ids)} dt={scene.dt:.4g}s "
          f"stages={scene.stage_names} cloud_height={scene.cloud_height:.4g}m", flush=True)
    stages.deposition(scene)
    if "loading" in cfg:
        stages.friction_switch(scene)
        footing.footing_stage(scene)
    state = measure.sample(scene)
    stages.progress(scene, scene.records[-1]["name"], state, force=True)
    arrays, sums = measure.final(scene)
    scene.timing["total"] = {"wall_s": time.perf_counter() - wall0, "cpu_s": time.process_time() - cpu0}
    meta = {"status": "ok", "seed": seed, "scene": cfg["name"], "config_hash": runfile.config_hash(raw),
            "yade_version": yade.config.version, "python_version": platform.python_version(),
            "numpy_version": np.__version__, "n_particles": len(scene.grain_ids),
            "box": {"x_min": -cfg["box_width"] / 2, "x_max": cfg["box_width"] / 2, "floor_h": 0.0},
            "dt": scene.dt, "stages": scene.records, "engines": scene.engine_names,
            "functors": scene.functor_names, "cloud_height": scene.cloud_height,
            "unbalanced_force": state["unbalanced_force"], "kinetic_energy": state["kinetic_energy"],
            "total_weight": scene.weight, "max_overlap_ratio": state["max_overlap_ratio"],
            "timing": scene.timing, **sums}
    if scene.footing is not None:
        meta["footing"] = scene.footing.summary()
    runfile.write_run(out, meta, **arrays)
    print(f"[scene] wrote {out} in {scene.timing['total']['wall_s']:.1f}s wall, "
          f"{O.iter} iterations", flush=True)


def main(argv):
    try:
        cfg, raw, seed, out = parse(argv)
    except scene_config.ConfigError as err:
        print(f"[scene] bad config: {err}", file=sys.stderr, flush=True)
        return 2
    try:
        run(cfg, raw, seed, out)
    except guards.Stop as stop:
        print(f"[scene] {stop}", file=sys.stderr, flush=True)
        print(f"[scene] {stop}", flush=True)
        return stop.code
    return 0


sys.exit(main(sys.argv[1:]))
