$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  A scene's optional `target:` block (an adaptive ensemble): the ensemble grows in batches until the relative
  standard error of the ensemble mean of every target quantity is at most `relative_se`, or until
  `max_count` packings were run. `seeds.count` is the first batch; after each batch a Snakemake
  checkpoint (decide_batch, workflow/rules/analyse.smk) reads the extracts of the runs so far and decides whether
  to run the next one (src/granular/stats/stopping.py). Not part of the scene's physics
  (scene.json, config_hash): changing it reruns only the decisions and what reads them, never a
  packing.
type: object
properties:
  relative_se:
    type: number
    exclusiveMinimum: 0
    exclusiveMaximum: 1
    description: >
      the target: the ensemble grows until SE/|mean| ≤ this for every (point, component) of the
      target, where mean and SE = sd/√M are over the M ok packings of the per-packing value (the
      extensive stress Σ^c of the point's cell; with measurement.mirror, the mean of the point's and
      its mirror's cells, the analysis' pooled point). E.g. 0.05 for 5 %
  max_count:
    type: integer
    minimum: 1
    description: >
      the most packings (seeds, failed runs included) the scene may run: the ensemble stops here even
      if the target is not met. At least seeds.count
  batch:
    type: integer
    minimum: 1
    description: >
      packings per batch after the first (default: seeds.count); the last batch is cut at max_count.
      On SLURM each batch is submitted as one array (profiles/slurm: slurm-array-jobs), so keep it at
      most the profile's `jobs` and `slurm-array-limit`
  points:
    type: array
    items: {type: string}
    minItems: 1
    uniqueItems: true
    description: "control points of the target, names of measurement.points (default: every point)"
  components:
    type: array
    items: {type: string, enum: [xx, zz]}
    minItems: 1
    uniqueItems: true
    default: [zz, xx]
    description: >
      extensive-stress components of the target (x–h axes). Normal components only: the shear's
      ensemble mean is 0 on the axis and in Case 1, where its relative SE has no finite target
required: [relative_se, max_count]
additionalProperties: false
