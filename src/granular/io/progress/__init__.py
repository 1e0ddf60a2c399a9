"""Progress on the console while a study runs (run.sh starts it beside Snakemake), with the time left,
and one line per scene at the end.

    .venv/bin/python -m granular.io.progress watch results/<study> [--interval 30] [--since <epoch s>] [--parent <pid>]
    .venv/bin/python -m granular.io.progress summary results/<study>

`watch` reads the per-packing YADE logs, `<scene>/logs/simulate/<seed>.log` and
`deposits/<id>/logs/<seed>.log` (a Case 2 deposition, shared by the scenes of one deposition), every
`--interval` seconds and prints one line per packing still running: scene, seed, stage, a progress
estimate, the wall time and the time left; and, with the plan of the run, one line for the study.
Nothing is printed when no packing runs and no plan is pending, so Snakemake's own lines stay
readable; once every planned packing is done the study line says so, once. `summary` prints, per
scene and Case 2 deposition, what was done and where its logs are.

| module | holds |
|---|---|
| `logs` | the packings' YADE logs: which are running, their `[progress]` records and stages, the finished ones read once each |
| `packing_estimate` | a running packing's progress in its stage and its time left |
| `study_line` | the study's line: the plan, what each kind of packing costs (measured, planned, projected or prior), the time left |
| `console_text` | how a time, a CPU amount, the clock and a running packing's line read on the console |
| `watcher` | the passes of `watch`, printed until run.sh is gone |
| `summary` | the `summary` lines: per scene and deposition, the packings done and failed, their CPU time, their logs |
| `__main__` | the command line |"""
