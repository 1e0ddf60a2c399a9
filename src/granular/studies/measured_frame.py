"""The buried frame measured on the packings, without the independence assumption (the study's
application, studies/application.py, assumes it).

A window of 𝒩 adjacent grains slides along each packing's band (every start position, never across
packings); the window means of ratio_zz (stats/correlation.py's normalisation) are the frame
pressures over their mean; CV₉₅ = (p₉₅ − p̄)/p̄ of all windows pooled, and N_eff measured on the
windows, s²/Var(window mean). Below 1/(1 − q) non-overlapping windows (20 for p₉₅) the quantile is
only indicative (biased low) and gets no interval. Errors: the unit bootstrap of
stats/correlation.py, a window belonging to the unit of its first grain (blocks max(block, 𝒩) grains
long for windows, so that one block's windows do not overlap the next block's): the interval ± t·SE
only, which covers what it says over synthetic ensembles of 12 packings, while the SE alone (a
pooled quantile's bootstrap over few packings: a few resamples give 2–3× the spread) is 1.1–1.2 of
the estimate's spread and is not reported (tests/test_calibration.py)."""

import numpy as np

from granular.stats.correlation import unit_bootstrap, unit_ids
from granular.studies import application

NAN = float("nan")


# ---------------------------------------------------------------------------------------------- #
# the frame: sliding windows of adjacent grains
# ---------------------------------------------------------------------------------------------- #
def window_means(values, n):
    """Means of every window of n adjacent values of one band (len − n + 1 of them)."""
    v = np.asarray(values, float)
    if len(v) < n:
        return np.zeros(0)
    c = np.concatenate([[0.0], np.cumsum(v)])
    return (c[n:] - c[:-n]) / n


def cv_quantile(p, q=0.95):
    """CV_q = (p_q − p̄)/p̄ of frame pressures p."""
    p = np.asarray(p, float)
    if len(p) == 0:
        return NAN
    mean = p.mean()
    return float((np.quantile(p, q) - mean) / mean)


def weighted_cv_quantile(sorted_p, counts, q=0.95):
    """cv_quantile of sorted_p (ascending) with value j repeated counts[r, j] times, for every row r
    of the integer counts (R, n) at once: the same linear quantile as np.quantile of the repeated
    array (its element i is the first j whose cumulative count exceeds i), without building it."""
    p, counts = np.asarray(sorted_p, float), np.asarray(counts, float)
    cum = np.cumsum(counts, axis=1)
    total = cum[:, -1]
    pos = (total - 1.0) * q
    lo = np.floor(pos)
    j = np.stack([np.minimum((cum <= b[:, None]).sum(1), len(p) - 1) for b in (lo, np.minimum(lo + 1, total - 1))], 1)
    value = p[j[:, 0]] + (pos - lo) * (p[j[:, 1]] - p[j[:, 0]])
    with np.errstate(all="ignore"):
        mean = np.einsum("rj,j->r", counts, p) / total  # einsum: see correlation.correlations
        return np.where(total > 0, (value - mean) / mean, np.nan)


def min_disjoint_windows(q=0.95):
    """Fewest non-overlapping windows for a measured p_q: 1/(1 − q) (20 for p₉₅). With fewer, the
    overlapping windows hold fewer independent frames than one beyond p_q, and their quantile is
    biased low (on independent grains: 0.04 for 2.8 disjoint windows of 100 against 0.09)."""
    return int(np.ceil(1.0 / (1.0 - q) - 1e-9))


def measured_frame(ratios, n, cfg, q=0.95, level=0.95, seed=0):
    """CV_q of the sliding-window means of n adjacent grains over every band (list of x-sorted
    ratio arrays, one per packing) with its bootstrap interval (units: packings, or blocks of
    max(block, n) grains; module docstring). `enough_windows` is false, and no interval is given,
    below min_disjoint_windows(q) non-overlapping windows: the value is then only indicative."""
    windows = [window_means(r, n) for r in ratios]
    units, n_units = unit_ids([len(w) for w in windows], max(cfg["block_grains"], n), cfg["min_units"])
    allw = np.concatenate(windows) if windows else np.zeros(0)
    alluid = np.concatenate(units) if units else np.zeros(0, int)
    out = {
        "N": int(n),
        "n_windows": int(len(allw)),
        "n_units": int(n_units),
        "n_disjoint_windows": int(sum(len(r) // n for r in ratios)),
        "cv95_windows": cv_quantile(allw, q),
        "cv95_windows_ci": [NAN, NAN],
        "cv_windows": float(np.std(allw, ddof=1) / np.mean(allw)) if len(allw) > 1 else NAN,
    }
    out["enough_windows"] = bool(out["n_disjoint_windows"] >= min_disjoint_windows(q))
    if n_units >= cfg["min_units"] and out["enough_windows"]:
        order = np.argsort(allw, kind="stable")
        sorted_w, sorted_uid = allw[order], alluid[order]

        rows = max(1, 4_000_000 // max(len(sorted_w), 1))  # resamples at a time: (rows, windows) arrays

        def stat(W):  # every window of a unit drawn k times counts k times (weighted_cv_quantile)
            return np.concatenate(
                [weighted_cv_quantile(sorted_w, W[i : i + rows][:, sorted_uid], q) for i in range(0, len(W), rows)]
            )[:, None]

        boot = unit_bootstrap(stat, n_units, cfg["bootstrap"], level, seed, batched=True)
        if boot:  # the interval alone: its bootstrap SE is 1.1–1.2 of the spread, the interval covers
            out["cv95_windows_ci"] = [float(boot[0][0]), float(boot[1][0])]  # (tests/test_calibration.py)
    return out


def frame_table(bands, corr, cfg, app_cfg, level=0.95, seed=0):
    """One row per 𝒩 of app_cfg["n_values"]: Erlang, independent draws from the band's own
    marginal of ratio_zz (application's Monte Carlo), the measured sliding windows, and the N_eff
    prediction (band_correlation's `corr`), each with its interval."""
    q, trials = app_cfg["quantile"], app_cfg["trials"]
    ratios = [b["ratio"]["zz"] for b in bands]
    pooled = np.concatenate(ratios) if ratios else np.zeros(0)
    zz = corr["components"]["zz"]
    var = float(np.var(pooled)) if len(pooled) else NAN
    rows = []
    for i, n in enumerate(int(v) for v in corr["n_values"]):
        row = {"N": n, "cv95_erlang": float(application.erlang_cv95(n, q))}
        if len(pooled):
            rng = np.random.default_rng([seed, 2, i])
            mc = application.cv95_monte_carlo(
                application.frame_pressures(application.empirical_sampler(pooled), n, trials, rng), q, level
            )
            row.update(
                {
                    "cv95_independent": mc["cv95"],
                    "cv95_independent_ci": mc["cv95_ci"],
                    "cv95_independent_se": mc["cv95_se"],
                }
            )
        else:
            row.update({"cv95_independent": NAN, "cv95_independent_ci": [NAN, NAN], "cv95_independent_se": NAN})
        row.update(measured_frame(ratios, n, cfg, q, level, seed + 7919 * (i + 1)))
        with np.errstate(all="ignore"):
            row["n_eff_windows"] = float(var / (row["cv_windows"] * np.mean(pooled)) ** 2) if len(pooled) else NAN
        row.update(
            {
                "inflation": zz["inflation"][i],
                "inflation_ci": [zz["inflation_ci"][0][i], zz["inflation_ci"][1][i]],
                "n_eff": zz["n_eff"][i],
                "n_eff_ci": [zz["n_eff_ci"][0][i], zz["n_eff_ci"][1][i]],
                "cv95_predicted": corr["predicted_cv95"][i],
                "cv95_predicted_ci": [corr["predicted_cv95_ci"][0][i], corr["predicted_cv95_ci"][1][i]],
            }
        )
        rows.append(row)
    return rows
