"""Rule gather: one scene's extracts → results/<study>/<scene>/ensemble.nc + failed_runs.tsv."""

from granular.io.ensemble_dataset import FORMAT, gather, scene_attrs, write_failed_runs
from granular.io.snakemake_job import start
from granular.physics import response
from granular.scene import control_points


def main(sm):
    log = start(sm)
    p = sm.params
    attrs = scene_attrs(FORMAT, p.study, sm.wildcards.scene, p.case, p.simulation, p.measurement, sm.rule)
    h_o = response.control_height(p.measurement["points"])
    lay = response.layout(h_o, p.simulation["mean_diameter"], p.simulation["box_width"] / 2, p.measurement["response"])
    failed = gather(sm.input.extracts, sm.output.ensemble, control_points(p.measurement), attrs, lay)
    write_failed_runs(failed, sm.output.failed)
    log.info("%s: %d runs, %d failed", sm.output.ensemble, len(sm.input.extracts), len(failed))


main(snakemake)
