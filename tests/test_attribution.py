"""The study the pipeline reproduces is I. G. Tejada, "Boussinesq-like problems in discrete media"
(CITATION.cff, docs/science.md). Every mention of its title in the repository names its author
beside it, the places a reader looks for it all mention it, and no other author is credited."""

import re
import subprocess

import pytest

from workflow_util import REPO

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

TITLE = "Boussinesq-like problems in discrete media"
AUTHOR = "Tejada"
NEAR = 200  # characters either side of the title (whitespace and comment marks collapsed)
# where a reader looks for the study: the README, the citation, the science, the study's scenes,
# the datasets' `references` attribute and the report's front page
MUST_MENTION = (
    "README.md",
    "CITATION.cff",
    "docs/science.md",
    "config/shared/study_scenes.yaml",
    "src/granular/io/ensemble_dataset.py",
    "workflow/report/workflow.rst",
)
# an author the study was once wrongly attributed to (spelt in two parts so that this file is not a
# mention of it)
WRONG_AUTHORS = ("Na" + "gy",)


def tracked_text_files():
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout
    for name in listed.decode().split("\0"):
        path = REPO / name
        if not name or not path.is_file():
            continue
        try:
            yield name, path.read_text()
        except UnicodeDecodeError:
            continue  # a binary file (bench data, figures)


def flat(text):
    """The text with comment marks, quotes, markup and line breaks collapsed to single spaces."""
    return re.sub(r"[\s#*>\"'`]+", " ", text)


def test_every_mention_of_the_title_names_the_author():
    found = set()
    for name, text in tracked_text_files():
        text = flat(text)
        for match in re.finditer(re.escape(TITLE), text, flags=re.IGNORECASE):
            found.add(name)
            window = text[max(0, match.start() - NEAR) : match.end() + NEAR]
            assert AUTHOR in window, f"{name}: the study's title without its author {AUTHOR} beside it"
    missing = [name for name in MUST_MENTION if name not in found]
    assert not missing, f"the study's title and author are missing from {missing}"


def test_no_other_author_is_credited():
    for name, text in tracked_text_files():
        for wrong in WRONG_AUTHORS:
            assert wrong not in text, f"{name} attributes the study to {wrong}; its author is {AUTHOR}"


def test_the_datasets_reference_names_author_and_title():
    from granular.io.ensemble_dataset import REFERENCE

    assert AUTHOR in REFERENCE and TITLE in REFERENCE
