"""The buried rigid frame (../shared/BRIEF.md, "Application").

A frame touching 𝒩 grains feels the mean p of their 𝒩 vertical extensive stresses. With iid
exponential grain stresses of mean μ, p is Erlang (Gamma with shape 𝒩 and scale μ/𝒩): mean μ,
coefficient of variation 1/√𝒩, and CV₉₅ = (p₉₅ − p̄)/p̄ = F⁻¹_Γ(𝒩, 1/𝒩)(0.95) − 1.

Monte Carlo: `trials` frames per 𝒩, each the mean of 𝒩 draws; p̄ = mean over the trials, p₉₅ their
0.95 sample quantile. Its Monte Carlo error comes from the distribution-free order-statistic
interval of the quantile (ranks n q ± z √(n q (1 − q))), divided by p̄. The draws come from an
exponential (the hypothesis) or by bootstrap from a measured sample (the real distribution).
"""

import numpy as np
from scipy import stats


def erlang_cv95(n, q=0.95):
    """Closed form CV_q = Γ⁻¹(q; shape 𝒩, scale 1/𝒩) − 1 (independent of the mean)."""
    n = np.asarray(n, float)
    return stats.gamma.ppf(q, n, scale=1.0 / n) - 1.0


def gaussian_cv95(n, q=0.95):
    """Large-𝒩 limit z_q/√𝒩 (central limit theorem)."""
    return stats.norm.ppf(q) / np.sqrt(np.asarray(n, float))


def exponential_sampler(mean=1.0):
    return lambda rng, size: rng.exponential(mean, size)


def empirical_sampler(values):
    """Bootstrap: draws with replacement from the measured (finite) values."""
    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    if len(values) == 0:
        raise ValueError("empirical sampler needs at least one finite value")
    return lambda rng, size: values[rng.integers(0, len(values), size)]


def frame_pressures(sampler, n, trials, rng, chunk=2_000_000):
    """`trials` frame pressures, each the mean of n draws (chunked to bound memory)."""
    out = np.empty(trials)
    per = max(1, chunk // max(n, 1))
    for start in range(0, trials, per):
        stop = min(trials, start + per)
        out[start:stop] = sampler(rng, (stop - start, n)).mean(axis=1)
    return out


def cv95_monte_carlo(pressures, q=0.95, level=0.95):
    """CV_q of a set of frame pressures with its order-statistic interval and standard error."""
    p = np.sort(np.asarray(pressures, float))
    m = len(p)
    mean = p.mean()
    cv = (np.quantile(p, q) - mean) / mean
    z = stats.norm.ppf(0.5 + level / 2)
    half = z * np.sqrt(m * q * (1 - q))
    lo_i, hi_i = int(np.clip(np.floor(m * q - half), 0, m - 1)), int(np.clip(np.ceil(m * q + half), 0, m - 1))
    ci = [(p[lo_i] - mean) / mean, (p[hi_i] - mean) / mean]
    return {
        "cv95": float(cv),
        "cv95_ci": [float(c) for c in ci],
        "cv95_se": float((ci[1] - ci[0]) / (2 * z)),
        "mean": float(mean),
        "cv": float(p.std(ddof=1) / mean),
    }


def application_table(n_values, trials=10_000, seed=0, empirical=None, q=0.95, level=0.95):
    """One row per 𝒩: Erlang closed form, 1/√𝒩, z_q/√𝒩, exponential Monte Carlo and (if a measured
    sample is given) bootstrap Monte Carlo from it. Seeded: seed → one stream per (source, 𝒩)."""
    rows = []
    for i, n in enumerate(int(v) for v in n_values):
        row = {
            "N": n,
            "cv95_erlang": float(erlang_cv95(n, q)),
            "inv_sqrt_N": float(1 / np.sqrt(n)),
            "cv95_gaussian": float(gaussian_cv95(n, q)),
        }
        rng = np.random.default_rng([seed, 0, i])
        mc = cv95_monte_carlo(frame_pressures(exponential_sampler(), n, trials, rng), q, level)
        row.update(_tagged(mc, "mc"))
        if empirical is not None:
            rng = np.random.default_rng([seed, 1, i])
            emp = cv95_monte_carlo(frame_pressures(empirical_sampler(empirical), n, trials, rng), q, level)
            row.update(_tagged(emp, "measured"))
        rows.append(row)
    return rows


def _tagged(res, tag):
    """cv95 → cv95_<tag>, cv95_ci → cv95_<tag>_ci, mean → mean_<tag>, …"""
    out = {}
    for k, v in res.items():
        head, _, tail = k.partition("_")
        out[f"{head}_{tag}" + (f"_{tail}" if tail else "")] = v
    return out
