"""Horizontal-band stress profile of a packing and its gravity regression σ_zz = γ (H − h), for one
packing (extraction) and for the ensemble-mean profile (analysis)."""

import warnings

import numpy as np
from scipy import stats


def band_profile(h, stress, area, keep, bin_height, top):
    """Area-weighted band averages σ = Σ Σ^m / Σ V^m of grains in `keep`, bands [k·dh, (k+1)·dh).

    Returns centres, sigma_xx, sigma_zz, summed area per band (bands from 0 to `top`)."""
    n_bins = max(1, int(np.ceil(top / bin_height)))
    k = np.floor(h[keep] / bin_height).astype(int)
    ok = (k >= 0) & (k < n_bins)
    k = k[ok]
    sxx = np.bincount(k, stress[keep][ok, 0, 0], n_bins)
    szz = np.bincount(k, stress[keep][ok, 1, 1], n_bins)
    a = np.bincount(k, area[keep][ok], n_bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (np.arange(n_bins) + 0.5) * bin_height, sxx / a, szz / a, a


def fit_gravity_profile(h, sigma_zz, sigma_xx, density, gravity):
    """Regress σ_zz = γ (H − h) over the given bands of a packing under its own weight (Case 2: the
    packing before the load, docs/science.md, Protocol, step 4). Returns H, γ, porosity n = 1 − γ/(ρ_s g), their
    standard errors, r², and K₀ by three definitions over the same bands (docs/measurements/k0.md): `K0` = Σ σ_xx / Σ σ_zz (the ratio of band sums, which weights the deep, highly
    stressed bands most; the one the continuum uses), `K0_band_mean` = the mean of the band ratios
    σ_xx/σ_zz (every band alike), `K0_slope` = the slope of σ_xx regressed on σ_zz (with intercept:
    the ratio of increments, blind to a constant offset such as a wall-arching deficit)."""
    h = np.asarray(h, float)
    szz = np.asarray(sigma_zz, float)
    sxx = np.asarray(sigma_xx, float)
    good = np.isfinite(h) & np.isfinite(szz) & np.isfinite(sxx)
    h, szz, sxx = h[good], szz[good], sxx[good]
    if len(h) < 3:
        raise ValueError(f"gravity regression needs at least 3 bands, got {len(h)}")
    fit = stats.linregress(h, szz)
    gamma = -fit.slope
    H = fit.intercept / gamma
    # H = a / γ with a the intercept, γ = −slope: first-order propagation, OLS cov(a, slope) = −h̄ var(slope)
    a = fit.intercept
    cov = -np.mean(h) * fit.stderr**2
    var_H = fit.intercept_stderr**2 / gamma**2 + a**2 * fit.stderr**2 / gamma**4 + 2 * a * cov / gamma**3
    solid = density * gravity
    return {
        "H": float(H),
        "H_se": float(np.sqrt(max(var_H, 0.0))),
        "gamma": float(gamma),
        "gamma_se": float(fit.stderr),
        "porosity": float(1.0 - gamma / solid),
        "porosity_se": float(fit.stderr / solid),
        "r2": float(fit.rvalue**2),
        "K0": float(np.sum(sxx) / np.sum(szz)),
        "K0_band_mean": float(np.mean(sxx / szz)),
        "K0_slope": float(stats.linregress(szz, sxx).slope),
        "n_bands": int(len(h)),
    }


def ensemble_profile(h, sigma_zz_runs, sigma_xx_runs, density, gravity, use=None):
    """σ_zz(h) regression of the ensemble-mean profile (mean over runs, NaN runs ignored) with
    fit_gravity_profile; `use` selects bands (default: finite, non-zero means).

    Its standard errors (H_se, gamma_se, porosity_se, K0_se) are a delete-one jackknife over the
    packings (the fit redone on the mean profile of the other M − 1), so they carry the
    packing-to-packing offsets of H and γ. The OLS residual SE of the mean profile's regression,
    which this replaced, sees the bands' scatter about one line (the floor, the surface, the walls)
    and not the packings' offsets: with six packings whose H differ by 3 mm it was 0.4 times the true
    spread (tests/test_sample_stats.py calibrates both). NaN SEs with fewer than 3 packings."""
    szz_runs, sxx_runs = np.asarray(sigma_zz_runs, float), np.asarray(sigma_xx_runs, float)
    szz, sxx = _mean_profile(szz_runs), _mean_profile(sxx_runs)
    if use is None:
        use = np.isfinite(szz) & np.isfinite(sxx) & (szz != 0)
    h_use = np.asarray(h)[use]
    fit = fit_gravity_profile(h_use, szz[use], sxx[use], density, gravity)
    keys = ("H", "gamma", "porosity", "K0")
    runs = [i for i in range(len(szz_runs)) if np.isfinite(szz_runs[i][use]).any()]
    m = len(runs)
    se = dict.fromkeys(keys, float("nan"))
    if m >= 3:
        loo = []
        for i in runs:
            rest = [j for j in runs if j != i]
            f = fit_gravity_profile(
                h_use, _mean_profile(szz_runs[rest])[use], _mean_profile(sxx_runs[rest])[use], density, gravity
            )
            loo.append([f[k] for k in keys])
        loo = np.asarray(loo)
        se = dict(zip(keys, np.sqrt((m - 1) / m * np.sum((loo - loo.mean(0)) ** 2, axis=0)).tolist(), strict=True))
    return {
        **fit,
        **{f"{k}_se": float(se[k]) for k in keys},
        "se_method": f"jackknife over the {m} packings",
        "n_packings": m,
        "profile_h": np.asarray(h, float).tolist(),
        "sigma_zz": szz.tolist(),
        "sigma_xx": sxx.tolist(),
        "used": np.asarray(use, bool).tolist(),
    }


def _mean_profile(runs):
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a band empty in every run: NaN
        return np.nanmean(runs, axis=0)
