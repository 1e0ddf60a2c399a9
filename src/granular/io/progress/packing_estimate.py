"""A running packing's progress in its stage and its time left, from its log's progress records
(logs.progress_records) and the scene's thresholds (logs.thresholds):
- a deposition (and every stage that ends at rest): how far the kinetic energy ratio KE/(W·D) and
  the unbalanced force have come down, on a log scale, from their peak in this log to the rest
  thresholds (`equilibrium`), the smaller of the two: 0 % at the peak, 100 % at rest;
- a footing stopped at the first reach of 2a·p (`until_force`): the footing's force over 2a·p.

The time left of a packing (`packing_left`), in wall seconds:
- from the earlier packings of the same kind (a scene's simulate jobs, a deposition's deposit jobs)
  that ended ok in this study: as many steps of the running stage as the longest of them took, less
  the steps done, at this packing's steps per second over the later half of the stage, plus the
  median wall time of their later stages (scaled by this packing's speed against theirs). Their step
  counts come from their logs' last line of each stage. The longest, not the median: identical
  scenes of other seeds take from 1 to 2 times as many steps, and an estimate that assumes the
  longer one falls as the packing runs instead of rising once it has passed the median;
- else, or when this packing has already run more steps than any earlier one, from its own trend:
  with a fraction f of the stage done (the largest so far) after e seconds in it, e·(1 − f)/f (later
  stages still from earlier packings when there are some). Before f reaches MIN_FRACTION it is
  unknown."""

import math
import statistics

from granular.io.progress.logs import progress_records, stage_runs
from granular.scene import until_force

MIN_FRACTION = 0.05  # below this fraction of a stage done, its own trend says nothing yet
RATE_LINES = 6  # a packing's steps per second: over its stage's last this many progress lines


def finite(values):
    return [v for v in values if isinstance(v, float) and math.isfinite(v)] or [0.0]


def log_fraction(peak, value, threshold):
    """Where value lies between peak (0) and threshold (1) on a log scale, clipped to [0, 1]."""
    if not math.isfinite(value) or value > peak:
        return 0.0
    if not (peak > 0 and value > 0 and threshold > 0) or peak <= threshold:
        return 1.0 if value <= threshold else 0.0
    return min(1.0, max(0.0, math.log(peak / value) / math.log(peak / threshold)))


def stage_fraction(same, eq, loading):
    """The fraction of the running stage done at each of its records `same` (module docstring)."""
    out = []
    ke_peak = unb_peak = 0.0
    for r in same:
        if r.get("stage") == "footing" and until_force(loading.get("approach")) and "footing_force/target" in r:
            out.append(min(1.0, max(0.0, r["footing_force/target"])))
            continue
        ke_peak = max(ke_peak, *finite([r.get("ke_ratio")]))
        unb_peak = max(unb_peak, *finite([r.get("unbalanced")]))
        out.append(
            min(
                log_fraction(ke_peak, r.get("ke_ratio", 0.0), eq["kinetic_energy"]),
                log_fraction(unb_peak, r.get("unbalanced", 0.0), eq["unbalanced_force"]),
            )
        )
    return out


def estimate(lines, eq, loading):
    """(stage, text) for the last [progress] line of a log, or None before the first one."""
    records = progress_records(lines)
    if not records:
        return None
    last = records[-1]
    stage = str(last.get("stage", "?"))
    if stage == "footing" and until_force(loading.get("approach")) and "footing_force/target" in last:
        ratio = last["footing_force/target"]
        return stage, f"force {ratio:.2f} of 2a·p, settlement {1e3 * last.get('settlement', 0.0):.1f} mm"
    same = [r for r in records if r.get("stage") == stage]
    ke_peak = max(finite(r.get("ke_ratio") for r in same))
    unb_peak = max(finite(r.get("unbalanced") for r in same))
    done = min(
        log_fraction(ke_peak, last.get("ke_ratio", 0.0), eq["kinetic_energy"]),
        log_fraction(unb_peak, last.get("unbalanced", 0.0), eq["unbalanced_force"]),
    )
    extra = ""
    if "footing_force/target" in last:
        extra = f", force {last['footing_force/target']:.2f} of 2a·p"
    return stage, (
        f"~{100 * done:.0f} % to rest (KE/(W·D) {last.get('ke_ratio', float('nan')):.1e} → "
        f"{eq['kinetic_energy']:.0e}, unbalanced {last.get('unbalanced', float('nan')):.2g} → "
        f"{eq['unbalanced_force']:g}){extra}"
    )


def history_of(finished):
    """{stage: {"steps": [...], "wall": [...], "rate": [...]}, "order": [stage, ...]} of the finished
    logs of one kind (lists of their stage_runs)."""
    hist = {"order": []}
    for runs in finished:
        for stage, steps, wall in runs:
            entry = hist.setdefault(stage, {"steps": [], "wall": [], "rate": []})
            entry["steps"].append(steps)
            entry["wall"].append(wall)
            if wall > 0 and steps > 0:
                entry["rate"].append(steps / wall)
            if stage not in hist["order"]:
                hist["order"].append(stage)
    return hist


def packing_left(records, eq, loading, hist=None):
    """(wall seconds left or None, how) of a running packing from its progress records (this
    attempt's) and the history of its kind (history_of; module docstring)."""
    if not records:
        return None, "no progress line yet"
    hist = hist or {"order": []}
    last = records[-1]
    stage = str(last.get("stage", "?"))
    runs = stage_runs(records[:-1]) if len(records) > 1 else []
    done_before = [r for r in runs if r[0] != stage]
    stage_start = sum(w for _, _, w in done_before)
    same = [r for r in records if r.get("stage") == stage and r.get("wall", 0.0) >= stage_start]
    steps = last.get("stage_iter")
    elapsed = last.get("wall", 0.0) - stage_start
    rate = None  # steps per wall second, over the later half of the stage's lines, once it has RATE_LINES
    window = same[-max(RATE_LINES, len(same) // 2) :]
    if steps is not None and len(window) >= RATE_LINES and window[-1]["wall"] > window[0]["wall"]:
        rate = (window[-1]["stage_iter"] - window[0]["stage_iter"]) / (window[-1]["wall"] - window[0]["wall"])
    # the later stages, from the earlier packings, at this packing's speed against theirs
    order = hist["order"]
    later = order[order.index(stage) + 1 :] if stage in order else []
    speed = 1.0
    if rate and stage in hist and hist[stage]["rate"]:
        speed = rate / statistics.median(hist[stage]["rate"])
    later_s = sum(statistics.median(hist[s]["wall"]) for s in later if hist[s]["wall"]) / (speed or 1.0)
    n = len(hist[stage]["steps"]) if stage in hist else 0
    if n and rate and rate > 0 and steps is not None:
        # as many steps as the longest earlier packing: an estimate that falls as the packing runs
        # (identical scenes of other seeds took 7 600 to 14 400 steps in the smoke run)
        target = max(hist[stage]["steps"])
        if steps < target:
            return (target - steps) / rate + later_s, f"steps of {n} earlier packing{'s' if n > 1 else ''}"
    fraction = max(stage_fraction(same, eq, loading) or [0.0])
    if fraction >= 1.0:
        return later_s, "stage done" if not later else f"later stages of {n} earlier packings"
    if fraction < MIN_FRACTION or elapsed <= 0:
        return None, "too early to tell"
    left = elapsed * (1 - fraction) / fraction + later_s
    return left, "its own trend" + (", later stages of earlier packings" if later_s else "")
