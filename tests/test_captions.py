"""Every report caption is valid reStructuredText: docutils reports nothing (an unescaped |x| is a
substitution reference, and Snakemake's report then shows an error box in place of the caption)."""

import io
import re
from pathlib import Path

import docutils.core
import pytest

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

CAPTIONS = sorted((Path(__file__).resolve().parents[1] / "workflow" / "report").glob("*.rst"))


@pytest.mark.parametrize("path", CAPTIONS, ids=[p.stem for p in CAPTIONS])
def test_caption_parses_without_docutils_messages(path):
    text = path.read_text().replace("{{ snakemake.wildcards.scene }}", "case1")
    messages = io.StringIO()
    docutils.core.publish_string(
        text, writer_name="null", settings_overrides={"warning_stream": messages, "report_level": 2}
    )
    assert messages.getvalue() == "", messages.getvalue()


@pytest.mark.parametrize("path", CAPTIONS, ids=[p.stem for p in CAPTIONS])
def test_caption_writes_symbols_as_the_report_renders_them(path):
    """A caret is printed as it is (reStructuredText has no superscript syntax): write σᵐ·Vᶜ, not
    σ^m·V^c (a caret inside ``literal`` text is code, and allowed)."""
    text = re.sub(r"``.*?``", "", path.read_text(), flags=re.S)
    assert "^" not in text, [line for line in text.splitlines() if "^" in line]
