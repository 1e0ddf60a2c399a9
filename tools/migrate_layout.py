"""Move results of the layout before studies into the folder of the study that made them.

Before configs named a `study:`, everything went straight under results/ (results/<scene>/runs/,
results/summary.json, results/tables/, …); now a config writes only under results/<study>/. The
workflow would ignore the old files and recompute them, so when it starts it looks for them (it
calls old_layout_entries() and old_layout_message() of this file: workflow/rules/paths.smk) and
stops, nothing run, moved or deleted, printing the `mkdir -p … && mv …` that moves them.

When: once, on a results/ that still has the old layout (the workflow stopped and said so). How:
from the folder that holds results/ (the repository, or the one given to snakemake with
--directory), naming the config that made the results as snakemake would get it:

    .venv/bin/python tools/migrate_layout.py --configfile config/config.yaml     # → results/default/
    .venv/bin/python tools/migrate_layout.py -n --configfile config/smoke.yaml   # print the command only
    .venv/bin/python tools/migrate_layout.py --config study=paper                # the study by name

The entries are renamed, not copied (the same as the printed `mv`), so the files keep their times and
Snakemake finds finished runs up to date: nothing is recomputed. An entry whose place in the study
folder is taken stops the move before anything moved. Then run the workflow again.
"""

import argparse
import glob
import os
import sys

# Outputs of the layout before studies (everything straight under results/): a scene's folder
# results/<scene>/ and the study's files. None of these paths exists in the layout of studies,
# where results/ holds only study folders.
OLD_LAYOUT_FILES = (
    "*/runs/*.npz",
    "*/extract/*.json",
    "*/ensemble.nc",
    "*/scene.json",
    "summary.json",
    "application.json",
    "independence.json",
    "report.html",
    "tables/*.csv",
    "figures/*.png",
    "logs/*.log",
)


def old_layout_entries(results="results"):
    """The entries of results/ that belong to the layout before studies (sorted), e.g. results/case1."""
    found = set()
    for pattern in OLD_LAYOUT_FILES:
        for path in glob.glob(os.path.join(results, pattern)):
            found.add("/".join(path.split(os.sep)[:2]))
    return sorted(found)


def move_command(entries, study):
    """The shell command that moves `entries` into results/<study>/ (mv keeps the files' times)."""
    return f"mkdir -p results/{study} && mv {' '.join(entries)} results/{study}/"


def old_layout_message(entries, study):
    """Why the workflow stops on an old layout, and the command (and this tool) that moves it."""
    target = f"results/{study}"
    return (
        f"results/ is laid out the old way, without a study folder: {', '.join(entries)}.\n"
        f"Every config now writes under results/<study>/ (this config's study: {study!r} -> {target}/), "
        "so these would be ignored and recomputed. Nothing was run, moved or deleted. Move them into "
        "the folder of the study that made them (config/config.yaml: default, smoke.yaml: smoke, "
        "stability.yaml: stability, knobs.yaml: knobs, paper.yaml: paper); if that is this config:\n"
        f"    {move_command(entries, study)}\n"
        "then run the same command again (mv keeps the files' times: finished runs are not redone).\n"
        f"Or let tools/migrate_layout.py move them, from the repository: {tool_command(study)}"
    )


def tool_command(study):
    """This tool's command line for the study, run from the repository, on the results/ here."""
    here, repo = os.path.realpath("."), os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
    return f".venv/bin/python tools/migrate_layout.py --config study={study}" + ("" if here == repo else f" -d {here}")


def migrate(study, entries):
    """Rename every entry into results/<study>/; refuse (moving nothing) if a place there is taken."""
    target = os.path.join("results", study)
    taken = [entry for entry in entries if os.path.lexists(os.path.join(target, os.path.basename(entry)))]
    if taken:
        names = ", ".join(os.path.basename(entry) for entry in taken)
        raise SystemExit(f"tools/migrate_layout.py: {target}/ already has {names}; nothing was moved")
    os.makedirs(target, exist_ok=True)
    for entry in entries:
        os.rename(entry, os.path.join(target, os.path.basename(entry)))


def main(argv):
    from results_dir import study_of  # tools/results_dir.py: the study as Snakemake reads the config

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], allow_abbrev=False)
    parser.add_argument("-n", "--dry-run", action="store_true", help="print the command, move nothing")
    parser.add_argument("-d", "--directory", default=".", help="the folder that holds results/ (default: here)")
    known, rest = parser.parse_known_args(argv)
    study = study_of(rest)  # before the chdir: config files are named from here, as for snakemake
    os.chdir(known.directory)
    entries = old_layout_entries()
    if not entries:
        print("tools/migrate_layout.py: results/ has no entry of the layout before studies; nothing to move")
        return
    if known.dry_run:
        print(move_command(entries, study))
        return
    migrate(study, entries)
    print(f"tools/migrate_layout.py: moved {', '.join(entries)} into results/{study}/")


if __name__ == "__main__":
    main(sys.argv[1:])
