$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  The `analysis:` block of config/*.yaml (src/granular/config_validation.py validates it and fills the
  defaults). Statistics in src/granular/physics/continuum.py, src/granular/stats/sample_stats.py, src/granular/studies/application.py, src/granular/analysis/.py.
type: object
properties:
  level:
    type: number
    exclusiveMinimum: 0
    exclusiveMaximum: 1
    default: 0.95
    description: confidence level of every interval (expected values, fits, regressions); the mean test's size is 1 − level
  seed:
    type: integer
    minimum: 0
    default: 20240501
    description: seed of every Monte Carlo / bootstrap draw of the analysis
  load_level:
    type: string
    enum: [surface, base]
    default: surface
    description: >
      Case 2: where the continuum's strip load sits for the hypothesis tests (the mean test, the
      predicted distributions, the principal frame, b-P and the rotation test). "surface": at each
      packing's fitted free surface H, what the study does (it reports the footing's displacement as
      very small); "base": at that packing's footing base. Both levels are always evaluated and
      reported side by side (analysis.json "levels", components.csv expected_surface/expected_base);
      this key only chooses which one the tests use.
  ks_mc:
    type: integer
    minimum: 0
    default: 199
    description: parametric-bootstrap samples for KS p-values with fitted parameters (scipy.stats.goodness_of_fit); 0 = plain kstest
  pdf_bins:
    type: integer
    minimum: 5
    default: 40
    description: histogram bins of the empirical PDFs
  application:
    type: object
    description: buried rigid frame (CV95 of the mean of N grain stresses)
    properties:
      scene: {type: string, default: case1, description: "scene whose measured sample feeds the measured-distribution Monte Carlo"}
      point: {type: string, default: O, description: "control point of that scene"}
      component: {type: string, enum: [xx, zz, xz, "11", "33", "13"], default: zz, description: "component drawn (vertical: zz)"}
      n_values:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        default: [1, 2, 3, 5, 10, 20, 50, 100, 200, 500]
        description: "grains under the frame, N = L_f / D"
      trials: {type: integer, minimum: 100, default: 10000, description: "Monte Carlo frames per N"}
      quantile: {type: number, exclusiveMinimum: 0.5, exclusiveMaximum: 1, default: 0.95, description: "the p_q in CV_q = (p_q − p̄)/p̄"}
    additionalProperties: false
    default: {}
  correlation:
    type: object
    description: >
      Spatial correlation of the cell stress along a band at each control height, the effective number
      of independent cells under a frame, and the frame measured as sliding windows of adjacent grains
      (src/granular/stats/correlation.py; from grains.nc). The frame's N values, trials and
      quantile are application's.
    properties:
      band_half_height_D:
        type: number
        exclusiveMinimum: 0
        default: 0.5
        description: "Δh/D of the band h ± Δh (one row of grains at 0.5); a scene's packing sample at that height uses its own band_half_height instead"
      wall_clearance:
        type: number
        minimum: 0
        description: "grains closer than this to a side wall are left out of the band [m] (default: the packing sample's wall_clearance, else measurement.profile.wall_clearance)"
      bin_width_D: {type: number, exclusiveMinimum: 0, default: 0.5, description: "width of the distance bins of the correlation function, in D"}
      max_distance_D: {type: number, exclusiveMinimum: 0, default: 20.0, description: "largest horizontal distance of a pair, in D"}
      max_lag: {type: integer, minimum: 1, default: 20, description: "largest lag in grains (x-order neighbours) of the lag correlations that give N_eff"}
      block_grains: {type: integer, minimum: 2, default: 25, description: "length in grains of a resampling block of the bootstrap when a band has fewer than min_units packings (one wide packing): much longer than the correlation length"}
      min_units: {type: integer, minimum: 2, default: 8, description: "fewest resampling units (packings, else blocks) for a bootstrap interval; below it the interval is NaN"}
      bootstrap: {type: integer, minimum: 0, default: 1000, description: "bootstrap resamples of every interval (0: none)"}
    additionalProperties: false
    default: {}
  bands:
    type: object
    description: >
      The pooled band samples (hypothesis (iv) with every grain of each control-height band:
      src/granular/stats/band_samples.py, band_tests.py; from grains.nc → <scene>/bands.nc,
      band_tests.json, tables/band_tests.csv, figures/band_ccdf.png). Resampling units: the
      packings, or analysis.correlation's blocks (block_grains, min_units) for one wide packing.
    properties:
      band_half_height_D:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: "Δh/D of the band h ± Δh (the response profile's h_O ± D); a scene's packing sample at that height uses its own band_half_height instead"
      wall_clearance:
        type: number
        minimum: 0
        description: "grains closer than this to a side wall are left out [m] (default: the packing sample's wall_clearance, else measurement.profile.wall_clearance)"
      region_edges:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
        default: [0.1, 0.2]
        description: "Case 2 |x| regions [m]: under the footing |x| ≤ a, beside a < |x| ≤ first, far first < |x| ≤ second (grains beyond are kept in bands.nc as `outer`, not tested)"
      below: {type: number, exclusiveMinimum: 0, default: 0.1, description: "the threshold t of P(Σ/E < t) (1 − e^−t for Exp(1): 0.095 at 0.1)"}
      bootstrap: {type: integer, minimum: 1, default: 1000, description: "unit resamples of the Gamma shape's interval, the KS nulls and the CCDF bands"}
      targets:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
        default: [0.1, 0.05]
        description: "half-widths of the mean ratio's and k's 95 % intervals whose packings the table gives (from the measured between-packing variance)"
    additionalProperties: false
    default: {}
additionalProperties: false
