"""The start every script run by a Snakemake `script:` directive shares (the scripts are glue:
`main(snakemake)` reads the job's files and params and calls granular/)."""

import logging
import sys

from granular.io.outputs import remove_stale_temporaries


def start(sm):
    """Send warnings, logging and uncaught errors of the script to its log file; returns a logger
    named after the rule. An uncaught error's traceback goes to the log, and its message (with the
    log's path) also to the job's own stderr, where Snakemake's console shows it. The temporaries a
    killed earlier job left beside this job's outputs (outputs.atomic_path) are removed: Snakemake
    runs one job per output at a time, so none of them is being written."""
    log = open(sm.log[0], "w")
    sys.stderr = log
    logging.basicConfig(stream=log, level=logging.INFO, format="%(asctime)s %(message)s", force=True)
    logging.captureWarnings(True)
    logger = logging.getLogger(sm.rule)
    for output in sm.output:
        for stale in remove_stale_temporaries(output):
            logger.info("removed %s, left by a killed writer", stale)

    def report(kind, error, traceback):
        logger.error("stopped by an error", exc_info=(kind, error, traceback))
        print(f"{kind.__name__}: {error}\n(log: {sm.log[0]})", file=sys.__stderr__, flush=True)

    sys.excepthook = report
    return logger


def fail(message):
    """Stop the job with `message` in its log (start) and on the job's own stderr, where Snakemake's
    console shows it."""
    logging.getLogger().error("%s", message)
    sys.stderr = sys.__stderr__
    sys.exit(message)


def per_run(paths, seeds):
    """{(scene, seed): path} of a flat list of per-run files listed scene by scene, seed by seed
    (`seeds`: scene → its seeds, in the order the rule listed the files)."""
    keys = [(scene, int(seed)) for scene, scene_seeds in seeds.items() for seed in scene_seeds]
    paths = list(paths)
    if len(paths) != len(keys):
        raise ValueError(f"{len(paths)} files for {len(keys)} (scene, seed) pairs")
    return dict(zip(keys, paths, strict=True))
