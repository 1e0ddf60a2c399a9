"""Entry point: yade -n -x -j1 yade/scene.py <scene config .json> <seed> <output .npz>

Builds the scene's stages (deposition; Case 2 adds friction switch and footing) from the config,
runs them to static equilibrium and writes the run file of yade/FORMAT.md. Exit codes: 0 ok,
2 bad config/arguments, 3 guard tripped, 4 not converged."""

import os
import sys

# yade execs this file with its own globals (__file__ is /usr/bin/yade): locate siblings by argv[0]
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))

import footing
import guards
import record
import scene_config
import stages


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
    stages.build(scene)
    print(
        f"[scene] {cfg['name']} seed={seed} N={len(scene.grain_ids)} dt={scene.dt:.4g}s "
        f"stages={scene.stage_names} cloud_height={scene.cloud_height:.4g}m",
        flush=True,
    )
    early = stages.deposition(scene) and "loading" in cfg
    if "stiffen" in scene.stage_names:  # deposition.stiffness_factor < 1: back to E, frictionless
        stages.stiffen(scene, to_rest=not early)
    if early:  # loading.switch_ke_ratio: friction on once landed
        stages.friction_switch(scene)
        stages.settle(scene)
    preload = None
    if "loading" in cfg:
        preload = record.preload(scene)  # the continuum is fitted on the packing before the load
        if not early:
            stages.friction_switch(scene)
        footing.footing_stage(scene)
    record.write(scene, raw, out, preload)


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
