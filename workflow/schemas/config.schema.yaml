$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the ensemble DEM stress-statistics workflow (config/*.yaml).
type: object
properties:
  study:
    type: string
    pattern: "^[A-Za-z][A-Za-z0-9_-]*$"
    description: "name of the study: everything this config makes goes under results/<study>/ (run files, extracts, datasets, tables, figures, summary.json, logs, benchmarks, report.html), so two configs with different names never share a file. Letters, digits, _ and -, starting with a letter"
  yade:
    type: object
    description: How the YADE scenes are run.
    properties:
      executable: {type: string, default: yade, minLength: 1, description: "yade launcher (Debian's yade runs under /usr/bin/python3)"}
      isolate_network: {type: boolean, default: true, description: "run YADE under `unshare --net --map-root-user`, so the ports YADE always opens are unreachable"}
      retries: {type: integer, minimum: 0, maximum: 5, default: 1, description: "Snakemake retries of a YADE job that crashed (guard and not-converged exits are recorded, never retried)"}
      runtime_minutes: {type: integer, minimum: 1, default: 30, description: "SLURM time limit per YADE job"}
      mem_mb: {type: integer, minimum: 100, default: 1000, description: "memory per YADE job"}
    additionalProperties: false
    default: {}
  scenes:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties:
      type: object
      properties:
        case: {type: integer, enum: [1, 2], description: "which case of the study the scene belongs to (report category)"}
        seeds:
          type: object
          properties:
            first: {type: integer, minimum: 0, description: "first seed (a negative seed is not reproducible in YADE)"}
            count: {type: integer, minimum: 1, description: "number of packings M"}
          required: [first, count]
          additionalProperties: false
        runtime_minutes: {type: integer, minimum: 1, description: "this scene's YADE job time limit (default: yade.runtime_minutes)"}
        mem_mb: {type: integer, minimum: 100, description: "this scene's YADE job memory (default: yade.mem_mb)"}
        expect: {type: string, enum: [pass, guard, not converged], default: pass, description: "stability matrix only: the verdict this scene must get, `pass` for every physically valid input; `guard` or `not converged` for a case built to fail (results/<study>/tables/stability.csv flags any other outcome)"}
        gather:
          type: object
          description: "what the gather writes for this scene besides ensemble.nc"
          properties:
            grains: {type: boolean, default: true, description: "write results/<study>/<scene>/grains.nc, every grain of every run (workflow/DATASET.md), and the scene's spatial correlation and measured frame from it (workflow/rules/grains.smk); false: neither (a large ensemble's grains.nc is GBs: workflow/DATASET.md)"}
          additionalProperties: false
          default: {}
        simulation: {$ref: "simulation.schema.yaml"}
        measurement: {$ref: "measurement.schema.yaml"}
      required: [case, seeds, simulation, measurement]
      additionalProperties: false
  analysis: {$ref: "analysis.schema.yaml", default: {}}
  stability_matrix: {type: boolean, default: false, description: "the scenes are the stability matrix (config/stability.yaml): rule all also writes results/<study>/tables/stability.csv (workflow/rules/stability.smk)"}
patternProperties:
  "_defaults$":
    type: object
    description: YAML anchors holding values shared by several scenes (merged with `<<:`); not read directly.
required: [study, scenes]
additionalProperties: false
