"""Entry point: yade -n -x -j1 yade/scene.py [--deposit | --from-deposit <deposit .yade.gz>] <scene config .json> <seed> <output>

Builds the scene's stages (deposition; Case 2 adds friction switch and footing) from the config,
runs them and writes the run file of yade/FORMAT.md. A Case 2 scene can be run in two halves that
meet at the deposited packing (yade/deposit.py): `--deposit` runs the deposition and writes the
saved packing (output .yade.gz); `--from-deposit` loads one and runs the footing stages (output the
run file). Exit codes: 0 ok, 2 bad config/arguments, 3 guard tripped, 4 not converged."""

import os
import sys

# yade execs this file with its own globals (__file__ is /usr/bin/yade): locate siblings by argv[0]
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))

import deposit
import footing
import guards
import record
import scene_config
import snapshots
import stages

USAGE = "arguments: expected [--deposit | --from-deposit <deposit .yade.gz>] <scene config .json> <seed> <output>"


def parse(argv):
    mode, source = "whole", None
    if argv[:1] == ["--deposit"]:
        mode, argv = "deposit", argv[1:]
    elif argv[:1] == ["--from-deposit"] and len(argv) > 1:
        mode, source, argv = "from_deposit", argv[1], argv[2:]
    if len(argv) != 3:
        raise scene_config.ConfigError(USAGE)
    cfg, raw = scene_config.load(argv[0])
    if mode != "whole" and "loading" not in cfg:
        raise scene_config.ConfigError(f"--deposit/--from-deposit: only a Case 2 scene (with loading) has one, {USAGE}")
    try:
        seed = int(argv[1])
    except ValueError:
        seed = -1
    if seed < 0:
        raise scene_config.ConfigError(f"seed: must be a non-negative integer, got {argv[1]!r}")
    return mode, source, cfg, raw, seed, argv[2], snapshots.requested()


def announce(scene):
    cfg = scene.cfg
    print(
        f"[scene] {cfg['name']} seed={scene.seed} N={len(scene.grain_ids)} dt={scene.dt:.4g}s "
        f"stages={scene.stage_names} cloud_height={scene.cloud_height:.4g}m",
        flush=True,
    )


WATCHED = []  # the scene whose snapshots are taken, for its frames up to a guard's stop (main)


def watch(scene, frames):
    """Take snapshots during the run if SCENE_SNAPSHOTS asked for them (yade/snapshots.py)."""
    scene.snapshots = None if frames is None else snapshots.Snapshots(scene, *frames)
    if scene.snapshots is not None:
        WATCHED.append(scene)
        stages.run_stage = scene.snapshots.around(stages.run_stage)  # every stage of this run, from here on


def deposited(cfg, seed, frames=None):
    """Build and deposit; Case 2: also the early friction switch and its settle, then the pre-load
    record. Returns (scene, preload or None)."""
    scene = stages.RunState(cfg, seed)
    stages.build(scene)
    announce(scene)
    watch(scene, frames)
    early = stages.deposition(scene) and "loading" in cfg
    if "stiffen" in scene.stage_names:  # deposition.stiffness_factor < 1: back to E, frictionless
        stages.stiffen(scene, to_rest=not early)
    if early:  # loading.switch_ke_ratio: friction on once landed
        stages.friction_switch(scene)
        stages.settle(scene)
    if scene.snapshots is not None:  # the deposition's last frame: before the footing is built
        scene.snapshots.finish("deposition")
    # the continuum is fitted on the packing before the load
    return scene, (record.preload(scene) if "loading" in cfg else None)


def loaded(scene):
    """The footing stages on a deposited packing: friction φ₁ first, unless the early switch did it.
    Whether it did is read from the stages that ran (a record "friction_switch"), not from the
    config: with loading.switch_ke_ratio set, a deposition that reaches rest at the check where the
    early switch would have come ends without it, and its packing still has φ₀."""
    if not any(record["name"] == "friction_switch" for record in scene.records):
        stages.friction_switch(scene)
    footing.footing_stage(scene)


def run(mode, source, cfg, raw, seed, out, frames):
    if mode == "from_deposit":
        scene, preload = deposit.load(source, cfg, raw, seed)
        announce(scene)
        watch(scene, frames)
        loaded(scene)
        extra = {
            "deposit": {
                "file": os.path.basename(source),
                "deposition_hash": deposit.identity_hash(raw),
                "machine": scene.deposit_machine,  # the deposition's, which may be another than the footing's
            }
        }
        record.write(scene, raw, out, preload, extra=extra)
        return
    scene, preload = deposited(cfg, seed, frames)
    if mode == "deposit":
        if scene.snapshots is not None:
            scene.snapshots.close()
        deposit.save(scene, raw, out, preload)
        print(f"[scene] wrote deposit {out}", flush=True)
        return
    if preload is not None:
        loaded(scene)
    record.write(scene, raw, out, preload)


def main(argv):
    try:
        mode, source, cfg, raw, seed, out, frames = parse(argv)
    except scene_config.ConfigError as err:
        print(f"[scene] bad config: {err}", file=sys.stderr, flush=True)
        return 2
    try:
        run(mode, source, cfg, raw, seed, out, frames)
    except deposit.DepositMismatch as err:
        print(f"[scene] bad deposit: {err}", file=sys.stderr, flush=True)
        return 2
    except guards.Stop as stop:
        print(f"[scene] {stop}", file=sys.stderr, flush=True)
        print(f"[scene] {stop}", flush=True)
        for scene in WATCHED:  # the frames up to the stop: how it went wrong
            scene.snapshots.close()
        return stop.code
    return 0


sys.exit(main(sys.argv[1:]))
