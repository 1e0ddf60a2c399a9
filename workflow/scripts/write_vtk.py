"""Rule vtk: the VTK files of one recorded state of one run (granular/vtk_export.py)."""

from granular import vtk_export
from granular.extraction import cell_areas
from granular.runfile import read_run
from granular.smk import fail, start


def main(sm):
    log = start(sm)
    run = read_run(sm.input.run)
    paths = {part: sm.output[part] for part in vtk_export.PARTS}
    if not run.ok:  # recorded as failed (failed_runs.tsv): empty files, so that the study goes on
        log.warning("run %s failed (%s): writing empty VTK files", sm.input.run, run.meta.get("cause"))
        vtk_export.write_empty(paths)
        return
    state = run if sm.wildcards.state == "final" else run.preload
    if state is None:
        fail(f"{sm.input.run}: no {sm.wildcards.state} state (only Case 2 records a pre-load state)")
    area = cell_areas(state, sm.params.mean_diameter)
    try:
        vtk_export.write_state(run, sm.wildcards.state, area, paths)
    except ValueError as err:
        fail(str(err))
    log.info("%d grains, %d contacts -> %s", len(state.id), len(state.contacts.id), sm.output.grains)


main(snakemake)
