"""The buried rigid frame (docs/science.md, "Application: the buried rigid frame").

A frame touching 𝒩 grains feels the mean p of their 𝒩 vertical extensive stresses. With iid
exponential grain stresses of mean μ, p is Erlang (Gamma with shape 𝒩 and scale μ/𝒩): mean μ,
coefficient of variation 1/√𝒩, and CV₉₅ = (p₉₅ − p̄)/p̄ = F⁻¹_Γ(𝒩, 1/𝒩)(0.95) − 1.

Monte Carlo: `trials` frames per 𝒩, each the mean of 𝒩 draws; p̄ = mean over the trials, p₉₅ their
0.95 sample quantile. Its Monte Carlo error is the delta method's for the ratio p₉₅/p̄: the variance
of p₉₅ from the distribution-free order-statistic interval of the quantile (ranks n q ± z √(n q (1 − q))),
that of p̄, and their covariance (Bahadur: −E[(p − p̄) 1{p ≤ p₉₅}] / (n f(p₉₅)), with 1/f(p₉₅) from the
same interval). The two covary positively, so the ratio scatters less than p₉₅/p̄ alone: the
quantile's interval divided by p̄ (this module's error bar before the delta method) was 1.3–1.6×
too wide, covering the true CV₉₅ 98.5–99.5 % of the time at a stated 95 % (tests/test_application.py calibrates it over
seeds). The draws come from an exponential (the hypothesis) or by bootstrap from a measured sample
(the real distribution).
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
    """CV_q of a set of frame pressures with its standard error (the module docstring's delta method)
    and the interval CV_q ± z SE."""
    p = np.sort(np.asarray(pressures, float))
    m = len(p)
    mean = p.mean()
    quantile = np.quantile(p, q)
    cv = (quantile - mean) / mean
    z = stats.norm.ppf(0.5 + level / 2)
    half = z * np.sqrt(q * (1 - q) / m)  # in probability: the ranks m q ± z √(m q (1 − q)), interpolated
    lo, hi = np.quantile(p, [max(q - half, 0.0), min(q + half, 1.0)])
    quantile_se = (hi - lo) / (2 * z)  # √(q(1 − q)/m) / f(p_q)
    inv_density = quantile_se / np.sqrt(q * (1 - q) / m) if q * (1 - q) > 0 else 0.0
    covariance = -np.mean((p - mean) * (p <= quantile)) * inv_density / m
    mean_var = p.var(ddof=1) / m
    ratio = quantile / mean
    var = (quantile_se**2 - 2 * ratio * covariance + ratio**2 * mean_var) / mean**2
    se = float(np.sqrt(max(var, 0.0)))
    return {
        "cv95": float(cv),
        "cv95_ci": [float(cv - z * se), float(cv + z * se)],
        "cv95_se": se,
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
