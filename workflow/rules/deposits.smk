# Deposits: the check of a study's deposits when a run starts (functions and the check only; the
# deposit and simulate rules are simulate.smk's).
import json
import re
import sys
from pathlib import Path

from snakemake.logging import logger

# A deposit that is not whole (truncated by a full disk or a copy cut short, its gzip stream broken)
# or whose status file is unreadable cannot be continued (yade/deposit_checks.py; the scene refuses
# it too, naming it). When a run starts, both files of such a deposit are removed and the log says
# so: the first run that needs the deposit (a footing run not made yet, a scene added) redoes that
# deposition, then the footing runs on it in every scene that shares it (their input is new), and
# no other. A dry run, a report build or an --unlock only say so. Not in a cluster job (not the main process).
CHANGES_NOTHING = ("--dry-run", "--dryrun", "--report", "--unlock", "--summary", "--detailed-summary", "--list")
CHANGES_NOTHING += ("--lint", "--dag", "--rulegraph", "--filegraph", "--touch", "--cleanup-metadata")


def changes_nothing(argv):
    """Whether this Snakemake runs no job (a dry run, -n alone or in -pn, a report build, ...)."""
    short = [a for a in argv if re.fullmatch(r"-[A-Za-z]+", a)]
    return any(a.startswith(CHANGES_NOTHING) for a in argv) or any(set(a[1:]) & set("nSDt") for a in short)


def corrupt_deposits():
    """[(state file, status file, why)] of this study's deposits that cannot be continued."""
    checks = yade_module("deposit_checks")
    found = []
    for status in sorted(Path(study_path("deposits")).glob("*/*.json")):
        if not re.fullmatch(r"\d+\.json", status.name):  # deposition.json is the deposition's config
            continue
        state = status.with_name(f"{status.stem}.yade.gz")
        problem = checks.status_problem(status)
        if problem is not None:
            found.append((state, status, f"its status file {status} is {problem}"))
        elif state.exists() and json.loads(status.read_text())["status"] == "ok":  # failed: state empty
            problem = checks.unreadable(state)
            if problem is not None:
                found.append((state, status, f"{checks.UNREADABLE}: {problem}"))
    return found


if workflow.is_main_process:
    for _state, _status, _why in corrupt_deposits():
        if changes_nothing(sys.argv):
            logger.warning(f"deposit {_state}: {_why}; a run removes it and redoes its deposition")
            continue
        _state.unlink(missing_ok=True)
        _status.unlink(missing_ok=True)
        logger.warning(
            f"deposit {_state}: {_why}: removed with its status: its deposition (seed {_status.stem}) is "
            "redone with the footing runs on it when a run file needs it"
        )
