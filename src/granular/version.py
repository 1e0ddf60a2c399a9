"""The workflow's version and the commit of the code that made an output (both go into every
dataset's attributes, beside the YADE version and the config hash).

Version scheme (docs/running.md, "Version"): MAJOR.MINOR.PATCH, tagged `v<version>` on main. MINOR rises
with any change of what a run measures or of an output format (run file, extract, dataset);
PATCH with fixes that leave both alone; MAJOR stays 0 until the formats are frozen."""

import subprocess

from granular.checkout import ROOT

__version__ = "0.14.1"


def source_commit(root=ROOT):
    """`git rev-parse HEAD` of the checkout this code runs from, `-dirty` appended when tracked
    files differ from it; "unknown" outside a git checkout (a tarball, a copied workflow)."""

    def git(*args):
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=30)

    try:
        head = git("rev-parse", "HEAD")
        if head.returncode != 0 or not (root / ".git").exists():
            return "unknown"
        dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"
    return head.stdout.strip() + ("-dirty" if dirty else "")
