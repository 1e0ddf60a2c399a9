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
    description: "How the YADE scenes are run: none of these keys is part of a scene (scene.json, config_hash), so changing one reruns no finished packing (a different YADE too: the run files record yade_version; use --forcerun simulate to redo them)"
    properties:
      executable: {type: string, default: yade, minLength: 1, description: "yade launcher (Debian's yade runs under /usr/bin/python3)"}
      isolate_network: {type: boolean, default: true, description: "run YADE under `unshare --net --map-root-user`, so the ports YADE always opens are unreachable"}
      retries: {type: integer, minimum: 0, maximum: 5, default: 1, description: "Snakemake retries of a YADE job that crashed (guard and not-converged exits are recorded, never retried)"}
      runtime_minutes: {type: integer, minimum: 1, default: 30, description: "SLURM time limit per YADE job"}
      mem_mb: {type: integer, minimum: 100, default: 1000, description: "memory per YADE job"}
      progress_interval_s: {type: number, exclusiveMinimum: 0, default: 10.0, description: "wall-clock seconds between YADE's progress lines in a simulate log. A print setting, not part of any scene: it is kept out of scene.json and the run files' config_hash, so changing it reruns nothing"}
      keep_deposits: {type: boolean, default: true, description: "keep the deposited packings of the Case 2 scenes (results/<study>/deposits/<id>/<seed>.yade.gz, ~2.5 MB per packing of 5000 grains) after every scene that shares them has run. true - a changed loading key (another footing protocol) reruns only that scene's footing stages; false - each is deleted once used (for large ensembles: the paper's 5324 packings would keep ~13 GB), and a change in one scene deposits again and reruns every scene that shares the deposition (bit-identical results, paid twice)"}
    additionalProperties: false
    default: {}
  scenes:
    type: object
    description: "the scenes of the study, by name (the name is the folder results/<study>/<scene>/)"
    minProperties: 1
    # a scene's name is its folder under results/<study>/; deposits, tables, figures and logs are the study's own
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$", not: {enum: [deposits, tables, figures, logs]}}
    additionalProperties:
      type: object
      description: "one scene: an ensemble of packings made the same way (seeds), the physics YADE runs (simulation) and what is measured in each packing (measurement)"
      properties:
        case: {type: integer, enum: [1, 2], description: "which case of the study the scene belongs to (report category)"}
        seeds:
          type: object
          description: "the packings of the ensemble: seeds first, first + 1, …, first + count − 1 (one run file each); more seeds later run only the new ones"
          properties:
            first: {type: integer, minimum: 0, description: "first seed (a negative seed is not reproducible in YADE)"}
            count: {type: integer, minimum: 1, description: "number of packings M; with a target, the first batch"}
          required: [first, count]
          additionalProperties: false
        runtime_minutes: {type: integer, minimum: 1, description: "this scene's YADE job time limit (default: yade.runtime_minutes)"}
        mem_mb: {type: integer, minimum: 100, description: "this scene's YADE job memory (default: yade.mem_mb)"}
        expect: {type: string, enum: [pass, guard, not converged], default: pass, description: "stability matrix only: the verdict this scene must get, `pass` for every physically valid input; `guard` or `not converged` for a case built to fail (results/<study>/tables/stability.csv flags any other outcome)"}
        gather:
          type: object
          description: "what the gather writes for this scene besides ensemble.nc"
          properties:
            grains: {type: boolean, default: true, description: "write results/<study>/<scene>/grains.nc, every grain of every run (workflow/DATASET.md), and the scene's spatial correlation and measured frame from it (gather_grains in workflow/rules/gather.smk, correlate_scene and independence in workflow/rules/analyse.smk); false: neither (a large ensemble's grains.nc is GBs: workflow/DATASET.md)"}
          additionalProperties: false
          default: {}
        snapshots:
          type: object
          description: "frames during the runs of chosen seeds, for a movie in ParaView (yade/FORMAT.md, \"Snapshots\"): YADE writes them to results/<study>/<scene>/snapshots/<seed>.npz beside the run file, the workflow turns each stage's into results/<study>/<scene>/vtk/<seed>_<stage>.pvd (one .vtm per frame). Off unless seeds and a stage are given. Not part of the scene's physics (a frame reads the state and changes nothing: a run with snapshots is bit-identical to one without): a change reruns only the chosen seeds' packings, which must run again to take the frames"
          properties:
            seeds: {type: array, items: {type: integer, minimum: 0}, uniqueItems: true, default: [], description: "the seeds whose runs take snapshots (those of the scene's seeds block that it has); none by default"}
            deposition: &snapshot_stage
              type: object
              description: "the stage's frames (the deposition: deposition, stiffen, settle; the footing: footing and the relax or hold after it): every_steps k - one at the stage's start and every k steps after it; or frames n - between n and 2n frames evenly spaced in steps, the spacing found during the run (the stage's length is not known in advance); the stage's last step is a frame too. Deposition: Case 1 scenes only (a Case 2 deposition is a job shared by the scenes of one deposition)"
              properties:
                every_steps: {type: integer, minimum: 1, description: "a frame every k steps"}
                frames: {type: integer, minimum: 2, description: "at least n frames (at most 2n + 1)"}
              minProperties: 1
              maxProperties: 1
              additionalProperties: false
            footing: *snapshot_stage
          additionalProperties: false
          default: {}
        simulation: {$ref: "simulation.schema.yaml", description: "the scene's physics, written to results/<study>/<scene>/scene.json for YADE: a change reruns the scene's packings"}
        measurement: {$ref: "measurement.schema.yaml", description: "what the extraction measures in each packing: a change re-extracts the packings without rerunning YADE"}
        target: {$ref: "target.schema.yaml", description: "optional: grow the ensemble in batches until the ensemble means are precise enough (seeds.count is the first batch; docs/running.md, Adaptive ensembles). Not part of the scene's physics: a change reruns only the batch decisions and what reads them, never a packing"}
      required: [case, seeds, simulation, measurement]
      additionalProperties: false
  analysis: {$ref: "analysis.schema.yaml", default: {}, description: "the statistics of the gathered ensembles and the buried-frame application: a change reruns only the analysis jobs that read the key"}
  studies:
    type: object
    default: {}
    description: "the studies across scenes this config asks for, beside every scene's own analysis; each names its scenes (docs/running.md, Configs)"
    properties:
      stability: {type: boolean, default: false, description: "every scene is a cell of the stability matrix (config/stability.yaml): rule all also writes results/<study>/tables/stability.csv (stability_table, workflow/rules/analyse.smk)"}
      knobs:
        type: object
        description: "error against cost of the numerical knobs (config/knobs.yaml) -> results/<study>/tables/knobs.csv and figures/knobs.png (knob_study, workflow/rules/analyse.smk)"
        properties:
          default: {type: string, description: "the scene at the default settings of every knob; each other scene of the study moves one knob away from it"}
          scenes: {type: array, items: {type: string}, minItems: 2, uniqueItems: true, description: "the study's scenes by name, the default among them"}
        required: [default, scenes]
        additionalProperties: false
      protocols:
        type: object
        description: "the Case 2 protocol study (config/case2_protocols.yaml): Case 2 scenes that differ only in their footing protocol and share one deposition (so every seed's packing is the same in all of them), compared side by side against the push speed -> results/<study>/tables/protocols.csv, protocol_steps.csv and figures/protocols.png (protocol_study, workflow/rules/analyse.smk)"
        properties:
          scenes: {type: array, items: {type: string}, minItems: 2, uniqueItems: true, description: "the scenes compared, by name: Case 2, one deposition, the same seeds"}
        required: [scenes]
        additionalProperties: false
    additionalProperties: false
  vtk:
    type: object
    description: "VTK files of recorded states for ParaView (docs/running.md, \"Looking at a packing: ParaView\"): results/<study>/<scene>/vtk/<seed>_<state>_{grains,contacts,boundaries}.vtu, state final (Case 2: loaded, at the footing's stop) and, in Case 2, preload. Written from the run files, after the simulation: changing this key reruns no packing"
    properties:
      seeds:
        description: "which seeds of every scene get VTK files: first (default) - the scene's first seed; none; or a list of seed numbers (each scene writes those of its seeds block that it has)"
        oneOf:
          - {type: string, enum: [first, none]}
          - {type: array, items: {type: integer, minimum: 0}, minItems: 1, uniqueItems: true}
        default: first
    additionalProperties: false
    default: {}
patternProperties:
  "_defaults$":
    type: object
    description: YAML anchors holding values shared by several scenes (merged with `<<:`); not read directly.
required: [study, scenes]
additionalProperties: false
