"""Benchmark suite: product deposition protocol vs the plain protocol, measured side by side.

    .venv/bin/python bench/run_bench.py [--quick] [--workdir DIR] [--seeds K] [--skip-plain-5000]

Runs YADE (one process at a time, -j1, isolated network) and a real Snakemake run on a bench config
in a scratch directory; prints one line per figure: `name: value ... ratio ...`; writes the figures
as JSON to <workdir>/bench.json. See bench/README.md."""

import argparse
import json
import math
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from bench_util import (
    BANDS,
    BENCH_RESULTS,
    CASE1,
    GRAINS,
    PLAIN,
    PY,
    REPO,
    RESULTS,
    bench_config,
    run_snakemake,
    run_yade,
    say,
    scene,
    steps_of,
    yade_startup_s,
)
from case2_cost import item_case2, item_case2_cost


def packing_cost(work, n, width, seed, plain_too=True):
    """(1) and (3): one Case 1 packing with each protocol."""
    prod_cfg = scene(n, width, CASE1)
    meta_p, wall_p, cpu_p = run_yade(prod_cfg, seed, work / f"product_{n}.npz")
    line = {
        "product": {
            "wall_s": wall_p,
            "cpu_s": cpu_p,
            "steps": steps_of(meta_p),
            "dt": meta_p["dt"],
            "sim_time": meta_p["stages"][0]["sim_time"],
            "cloud_height": meta_p["cloud_height"],
            "meta": meta_p,
        }
    }
    if plain_too:
        meta_q, wall_q, cpu_q = run_yade(scene(n, width, CASE1, PLAIN), seed, work / f"plain_{n}.npz")
        line["plain"] = {
            "wall_s": wall_q,
            "cpu_s": cpu_q,
            "steps": steps_of(meta_q),
            "dt": meta_q["dt"],
            "sim_time": meta_q["stages"][0]["sim_time"],
            "cloud_height": meta_q["cloud_height"],
            "meta": meta_q,
        }
    return line


def settled_height(path):
    with np.load(path, allow_pickle=False) as d:
        return float(np.sort(d["h"] + d["r"])[-20:].mean())


def item_floor(work, n, cost):
    """(3) steps against the free-fall floor: the top of the start cloud falls to the settled top."""
    for proto in ("product", "plain"):
        if proto not in cost:
            continue
        c = cost[proto]
        H = settled_height(work / f"{proto}_{n}.npz")
        fall = max(c["cloud_height"] - H, 0.0)
        t_ff = math.sqrt(2 * fall / GRAINS["gravity"])
        floor = t_ff / c["dt"]
        say(
            f"3.steps_vs_floor.{proto}",
            f"{c['steps']} steps, free-fall floor {floor:.0f} steps "
            f"(cloud {c['cloud_height']:.3f} m -> H {H:.3f} m, t_ff {t_ff:.3f} s, dt {c['dt']:.3g} s); "
            f"ratio {c['steps'] / floor:.2f} (target <= 2)",
            steps=c["steps"],
            floor=floor,
            ratio=c["steps"] / floor,
        )


def report_overhead(name, smk, smk_wall, ds):
    """(5) everything Snakemake did beyond the YADE processes themselves, per run. YADE time per run
    is the scene's wall_time plus YADE's start-up (measured here with an empty script)."""
    startup = yade_startup_s()
    runs = sum(d.sizes["run"] for d in ds.values())
    scene_wall = sum(float(d["wall_time"].sum()) for d in ds.values())
    yade_wall = scene_wall + startup * runs
    tsv = {}
    for kind in ("simulate", "extract"):
        tsv[kind] = sum(
            float(line.split("\t")[0])
            for f in smk.glob(f"{BENCH_RESULTS}/*/benchmarks/{kind}/*.tsv")
            for line in f.read_text().splitlines()[1:]
        )
    tsv["gather"] = sum(
        float(f.read_text().splitlines()[1].split("\t")[0])
        for f in smk.glob(f"{BENCH_RESULTS}/*/benchmarks/gather.tsv")
    )
    overhead = smk_wall - yade_wall
    say(
        name,
        f"snakemake wall {smk_wall:.1f} s for {runs} runs, YADE wall {yade_wall:.1f} s; "
        f"per run: YADE {yade_wall / runs:.2f} s (start-up {startup:.2f} s + scene {scene_wall / runs:.2f} s), "
        f"extraction {tsv['extract'] / runs:.2f} s, gather {tsv['gather'] / runs:.3f} s, simulate-job "
        f"wrapper {(tsv['simulate'] - yade_wall) / runs:.2f} s, all non-YADE {overhead / runs:.2f} s; "
        f"ratio {overhead / yade_wall:.3f} (target <= 0.05); counting YADE's start-up as overhead too "
        f"{(smk_wall - scene_wall) / scene_wall:.3f}",
        snakemake_wall=smk_wall,
        yade_wall=yade_wall,
        yade_startup_s=startup,
        scene_wall=scene_wall,
        runs=runs,
        extract_s=tsv["extract"],
        gather_s=tsv["gather"],
        simulate_job_s=tsv["simulate"],
        ratio=overhead / yade_wall,
        ratio_with_startup=(smk_wall - scene_wall) / scene_wall,
    )


def item_overhead_full_size(work, n, width, seeds):
    """(5) at the product's own size: product runs only (the plain protocol would cost minutes each)."""
    smk = work / "smk_full"
    smk_wall, ds = run_snakemake(smk, bench_config(n, width, seeds, (("bench_product", {}),)), ["bench_product"])
    report_overhead(f"5.pipeline_overhead.N{n}", smk, smk_wall, ds)


def item_ensemble(work, n, width, seeds):
    """(2) faithfulness and (5) overhead from one real Snakemake run of both protocols."""
    smk = work / "smk"
    smk_wall, ds = run_snakemake(smk, bench_config(n, width, seeds), ["bench_product", "bench_plain"])
    for label, get in (
        ("porosity", lambda d: d["porosity"].values),
        ("H", lambda d: d["H"].values),
        ("K0", lambda d: d["K0"].values),
        ("Sigma_zz_O", lambda d: d["extensive_stress"].sel(point="O", component="zz").values),
        ("steps", lambda d: d["iterations"].values),
        ("cpu_s", lambda d: d["cpu_time"].values),
    ):
        a, b = (np.asarray(get(ds[s]), float) for s in ("bench_product", "bench_plain"))
        se_a, se_b = a.std(ddof=1) / math.sqrt(len(a)), b.std(ddof=1) / math.sqrt(len(b))
        se = math.hypot(se_a, se_b)
        z = (a.mean() - b.mean()) / se if se > 0 else float("nan")
        tag = "faithfulness" if label not in ("steps", "cpu_s") else "ensemble_cost"
        extra = "(target |d| <= 1 SE)" if tag == "faithfulness" else f"plain/product {b.mean() / a.mean():.2f}"
        say(
            f"2.{tag}.{label}",
            f"product {a.mean():.5g} ± {se_a:.2g}, plain {b.mean():.5g} ± {se_b:.2g} "
            f"(M = {len(a)}, {len(b)}); difference {z:+.2f} SE {extra}",
            product=a.mean(),
            product_se=se_a,
            plain=b.mean(),
            plain_se=se_b,
            diff_in_se=z,
        )
    report_overhead(f"5.pipeline_overhead.N{n}", smk, smk_wall, ds)
    return smk


def item_raw_rate(work, n, width, cost):
    """(4) particle-steps per CPU second: product scene (deposition) vs a settled packing with no checks."""
    c = cost["product"]
    prod_rate = n * c["steps"] / c["meta"]["timing"]["deposition"]["cpu_s"]
    out, _, _ = run_yade(
        scene(n, width, CASE1),
        0,
        work / f"raw_{n}.npz",
        script=REPO / "bench" / "raw_rate.py",
        extra=[str(work / f"product_{n}.npz"), str(max(2000, 10_000_000 // n))],
    )
    raw = json.loads(out.strip().splitlines()[-1])
    say(
        "4.yade_rate",
        f"product deposition {prod_rate:.3g} particle-steps/CPU-s, raw dense packing "
        f"{raw['particle_steps_per_cpu_s']:.3g} (N = {n}, {raw['steps']} steps, {raw['contacts']} contacts); "
        f"ratio {prod_rate / raw['particle_steps_per_cpu_s']:.2f} (target >= 0.8)",
        product=prod_rate,
        raw=raw["particle_steps_per_cpu_s"],
        ratio=prod_rate / raw["particle_steps_per_cpu_s"],
    )


GATHER_CHILD = r"""
import json, resource, sys, time
from pathlib import Path
from granular.scene import control_points
from granular.io.ensemble_dataset import gather

meas = json.loads(sys.argv[2])
paths = sorted(Path(sys.argv[1]).glob("*.json"), key=lambda p: int(p.stem))
t0 = time.perf_counter()
gather(paths, Path(sys.argv[1]) / "ensemble.nc", control_points(meas), {{"scene": "bench", "case": 1}})
wall = time.perf_counter() - t0
print(json.dumps({{"n": len(paths), "wall_s": wall, "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}))
"""


def item_gather(work, sizes, template_run, simulation):
    """(6) gather of synthetic extracts made from one real extract (same size and layout)."""
    from granular.io.runfile import read_run
    from granular.physics.extraction import extract_run

    meas = {"control_volume": 2.5e-5, "points": {"O": [0.0, 0.10], "A": [0.05, 0.10]}, "mirror": True, "profile": BANDS}
    base = extract_run(read_run(template_run), meas, simulation)
    size_kb = len(json.dumps(base)) / 1024
    rows = []
    rng = np.random.default_rng(0)
    for n in sizes:
        d = work / f"gather_{n}"
        d.mkdir(exist_ok=True)
        for seed in range(1, n + 1):
            e = json.loads(json.dumps(base))
            e["seed"] = seed
            e["meta"]["seed"] = seed
            for p in e["points"].values():
                p["extensive_stress"] = (np.asarray(p["extensive_stress"]) * rng.exponential()).tolist()
            (d / f"{seed}.json").write_text(json.dumps(e))
        proc = subprocess.run(
            [PY, "-c", GATHER_CHILD.format(), str(d), json.dumps(meas)],
            capture_output=True,
            text=True,
        )
        if proc.returncode:
            raise RuntimeError(proc.stderr[-2000:])
        rows.append(json.loads(proc.stdout.strip().splitlines()[-1]))
        say(
            f"6.gather.{n}",
            f"{n} extracts ({size_kb:.0f} kB each, {len(base['points'])} points, "
            f"{len(base['profile']['h'])} bins): {rows[-1]['wall_s']:.2f} s, peak RSS {rows[-1]['max_rss_mb']:.0f} MB",
            **rows[-1],
        )
    a, b = rows[0], rows[-1]
    say(
        "6.gather.scaling",
        f"time ×{b['wall_s'] / a['wall_s']:.1f} for runs ×{b['n'] / a['n']:.0f} "
        f"(linear = ×{b['n'] / a['n']:.0f}); peak RSS ×{b['max_rss_mb'] / a['max_rss_mb']:.2f} "
        f"(flat = ×1, target < 1024 MB at {b['n']})",
        time_ratio=b["wall_s"] / a["wall_s"],
        rss_ratio=b["max_rss_mb"] / a["max_rss_mb"],
        rss_mb=b["max_rss_mb"],
    )


def item_scaling(work, ns, column_width_per_n, known):
    """(7) product cost against N at constant column height (L ∝ N)."""
    cpu = {}
    for n in ns:
        if n in known:
            cpu[n] = known[n]
            continue
        _, _, c = run_yade(scene(n, n * column_width_per_n, CASE1), 1, work / f"scale_{n}.npz")
        cpu[n] = c
    x, y = np.log(list(cpu)), np.log(list(cpu.values()))
    slope = np.polyfit(x, y, 1)[0]
    say(
        "7.cost_vs_N",
        ", ".join(f"N={n}: {c:.1f} CPU-s" for n, c in cpu.items())
        + f"; fitted exponent {slope:.2f} (L ∝ N, same column height)",
        cpu=cpu,
        exponent=slope,
    )


def item_core_hours(c1_5000, c2_cpu, c2_n, overhead_ratio, exponent):
    from granular.config_files import load

    paper = load(REPO / "config" / "paper.yaml")["scenes"]
    c2_5000 = c2_cpu * (5000 / c2_n) ** exponent  # ∝ N underestimated it 3× (RESULTS.md)
    m1, m2 = paper["case1"]["seeds"]["count"], paper["case2"]["seeds"]["count"]
    n_pack = paper["packing"]["simulation"]["n_particles"]
    c_pack = c1_5000 * n_pack / 5000
    total = (m1 * c1_5000 + m2 * c2_5000 + c_pack) * (1 + max(overhead_ratio, 0)) / 3600
    say(
        "8.paper_core_hours",
        f"Case 1 {m1} × {c1_5000:.0f} s + Case 2 {m2} × {c2_5000:.0f} s (scaled ×{(5000 / c2_n) ** exponent:.1f} "
        f"from N={c2_n} with the fitted exponent {exponent:.2f}) + packing sample N={n_pack} {c_pack:.0f} s (scaled ∝ N), × (1 + overhead "
        f"{overhead_ratio:.3f}) = {total:.0f} core-hours",
        core_hours=total,
        case1_s=c1_5000,
        case2_s=c2_5000,
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="reduced sizes (minutes)")
    ap.add_argument("--workdir", type=Path)
    ap.add_argument("--seeds", type=int, help="ensemble size per protocol (default 12, quick 3)")
    ap.add_argument("--packing-n", type=int, help="N of the side-by-side packing (default 5000, quick 1000)")
    ap.add_argument("--skip-packing", action="store_true", help="debugging: skip figures 1, 3, 4")
    ap.add_argument(
        "--case2-only",
        action="store_true",
        help="only figure 9: Case 2 protocols side by side, two at a time (at N = 5000 the plain protocol alone is 600 000 steps, 30-100 min of one core)",
    )
    args = ap.parse_args()
    work = args.workdir or Path(tempfile.mkdtemp(prefix="bench-"))
    work.mkdir(parents=True, exist_ok=True)
    q = args.quick
    if args.case2_only:
        n = args.packing_n or (600 if q else 5000)
        print(f"# bench case2 workdir={work} N={n} L={n / 5000}; {time.strftime('%Y-%m-%d %H:%M')}", flush=True)
        item_case2_cost(work, n, n / 5000)
        (work / "bench.json").write_text(json.dumps(RESULTS, indent=1, default=float))
        return
    n1 = args.packing_n or (1000 if q else 5000)
    width1 = n1 / 5000  # L ∝ N: the column stays ≈ 0.5 m high like N = 5000, L = 1 m
    seeds = args.seeds or (3 if q else 12)
    ens_n, ens_width = (300, 0.15) if q else (1000, 0.2)  # full: column ≈ 0.5 m as at N = 5000, L = 1 m
    t0 = time.perf_counter()
    print(
        f"# bench {'--quick ' if q else ''}workdir={work} packing N={n1} L={width1} ensemble N={ens_n} "
        f"L={ens_width} seeds={seeds} per protocol; {time.strftime('%Y-%m-%d %H:%M')}",
        flush=True,
    )

    if args.skip_packing:
        cost = {}
    else:
        cost = packing_cost(work, n1, width1, 1)
        report_packing(work, n1, width1, cost)
    smk = item_ensemble(work, ens_n, ens_width, seeds)
    if not q:
        item_overhead_full_size(work, 5000, 1.0, 2)
    overhead = RESULTS[f"5.pipeline_overhead.N{5000 if not q else ens_n}"]["ratio"]
    ns = [300, 600, 1000] if q else [1250, 2500, 5000]
    item_scaling(work, ns, 1 / 5000, {n1: cost["product"]["cpu_s"]} if cost else {})
    run_file = next((smk / BENCH_RESULTS / "bench_product" / "runs").glob("*.npz"))
    item_gather(
        work,
        [100, 1000] if q else [1000, 10000],
        run_file,
        {"mean_diameter": 0.01, "density": 2600.0, "gravity": 9.81, "box_width": ens_width},
    )
    c2_n, c2_width = (300, 0.15) if q else (1250, 0.25)  # full: column ≈ 0.5 m as at N = 5000
    c2 = item_case2(work, c2_n, c2_width)
    item_case2_cost(work, 600 if q else 5000, 0.12 if q else 1.0)
    fit = RESULTS["7.cost_vs_N"]
    c1_5000 = fit["cpu"].get(5000) or max(fit["cpu"].items())[1] * (5000 / max(fit["cpu"])) ** fit["exponent"]
    item_core_hours(c1_5000, c2, c2_n, overhead, fit["exponent"])
    print(f"# total bench wall {time.perf_counter() - t0:.0f} s", flush=True)
    for v in cost.values():
        v.pop("meta", None)
    (work / "bench.json").write_text(json.dumps(RESULTS, indent=1, default=float))


def report_packing(work, n1, width1, cost):
    p, b = cost["product"], cost["plain"]
    say(
        "1.case1_packing_cost",
        f"N={n1} L={width1} m: product {p['cpu_s']:.1f} CPU-s / {p['wall_s']:.1f} s wall, "
        f"{p['steps']} steps (dt {p['dt']:.3g}); plain {b['cpu_s']:.1f} CPU-s / {b['wall_s']:.1f} s wall, "
        f"{b['steps']} steps (dt {b['dt']:.3g}); speed-up {b['cpu_s'] / p['cpu_s']:.2f}× CPU, "
        f"{b['wall_s'] / p['wall_s']:.2f}× wall (target >= 20)",
        product_cpu=p["cpu_s"],
        plain_cpu=b["cpu_s"],
        product_steps=p["steps"],
        plain_steps=b["steps"],
        speedup_cpu=b["cpu_s"] / p["cpu_s"],
        speedup_wall=b["wall_s"] / p["wall_s"],
    )
    item_floor(work, n1, cost)
    item_raw_rate(work, n1, width1, cost)


if __name__ == "__main__":
    main()
