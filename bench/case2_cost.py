"""Bench figure 9: a Case 2 packing's CPU time under today's default protocol, the defaults of an
earlier commit and the plain protocol, run side by side (run_bench.py --case2-only)."""

from concurrent.futures import ThreadPoolExecutor

from bench_util import CASE2, PLAIN, REPO, run_yade, say, scene, steps_of

# Case 2 protocols side by side: the default of main 4ec6b86 (its 0.01 m footing; every other key
# as the schema's defaults, which are 4ec6b86's: a footing pushed at 5 cm/s and held at 2a·p until
# rest after a deposition to rest), and today's default, read from config/config.yaml
PREVIOUS_DEFAULT = {"loading": {"footing_thickness": 0.01}}


def default_case2():
    """The deposition and loading keys of config/config.yaml's Case 2 scene (figure 9's "default")."""
    from granular.config_files import load

    sim = load(REPO / "config" / "config.yaml")["scenes"]["case2"]["simulation"]
    return {"deposition": sim["deposition"], "loading": sim["loading"]}


def item_case2(work, n, width):
    meta, wall, cpu = run_yade(scene(n, width, CASE2), 1, work / f"case2_{n}.npz")
    say(
        "8.case2_packing",
        f"N={n}, L={width} m: {cpu:.1f} CPU-s, {wall:.1f} s wall, deposition "
        f"{steps_of(meta)} + footing {steps_of(meta, 'footing')} steps",
        cpu_s=cpu,
        n=n,
        steps_dep=steps_of(meta),
        steps_footing=steps_of(meta, "footing"),
    )
    return cpu


def stage_steps(meta):
    """Steps per stage of a Case 2 packing: deposition (with stiffen and settle), footing approach
    (push or load ramp) and footing hold (FORMAT.md footing.approach_steps, hold_steps)."""
    foot = meta["footing"]
    dep = sum(s["iterations"] for s in meta["stages"] if s["name"] != "footing")
    approach = foot.get("approach_steps", steps_of(meta, "footing"))
    return {"deposition": dep, "approach": approach, "hold": steps_of(meta, "footing") - approach}


def item_case2_cost(work, n, width, seed=1):
    """(9) one Case 2 packing per protocol at the study's geometry, side by side: today's default
    against the previous default (target >= 5×) and the plain protocol (target >= 15×)."""
    runs = {}
    protocols = {"plain": PLAIN, "default": default_case2(), "previous_default": PREVIOUS_DEFAULT}

    def one(tag):  # the scene's own CPU time (meta timing): the runs share the machine's cores
        meta, wall, _ = run_yade(scene(n, width, CASE2, protocols[tag]), seed, work / f"case2cost_{tag}.npz")
        return tag, meta, wall

    # side by side, two at a time (plain, the longest, first): the three see the same load
    with ThreadPoolExecutor(max_workers=2) as pool:
        done = list(pool.map(one, protocols))
    for tag, meta, wall in done:
        runs[tag] = {
            "cpu_s": meta["timing"]["total"]["cpu_s"],
            "wall_s": wall,
            "steps": stage_steps(meta),
            "settlement_mm": 1e3 * meta["footing"]["settlement"],
        }
    new = runs["default"]

    def describe(r):
        st = r["steps"]
        return (
            f"{r['cpu_s']:.1f} CPU-s (deposition {st['deposition']} + approach {st['approach']} + hold "
            f"{st['hold']} steps, settlement {r['settlement_mm']:.1f} mm)"
        )

    for tag, target in (("previous_default", 5), ("plain", 15)):
        ratio = runs[tag]["cpu_s"] / new["cpu_s"]
        steps_ratio = sum(runs[tag]["steps"].values()) / sum(new["steps"].values())
        say(
            f"9.case2.vs_{tag}",
            f"N={n} L={width} m seed {seed}: default {describe(new)}; {tag} "
            f"{describe(runs[tag])}; speed-up {ratio:.2f}× in CPU-s, {steps_ratio:.2f}× in steps (target >= {target})",
            speedup=ratio,
            steps_speedup=steps_ratio,
            default=new,
            other=runs[tag],
        )
