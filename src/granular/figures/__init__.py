"""The report's figures, one module per report section, on the shared style of figures/style.py
(sizes, labels, atomic saving, label placement; its docstring has the legibility rules):
distributions.py (a scene's PDFs and tails), profile.py (its profile, convergence), packing.py (the
packing with its force chains), study.py (b–P, the buried frame, the knob study),
band_correlation.py (the band correlation and the measured frame), target.py (adaptive ensembles),
protocols.py (the Case 2 protocol study) and response.py (Case 2's response to the footing). The
scripts call the figure functions below through `granular.figures`."""

from granular.figures.distributions import pdf_figure
from granular.figures.packing import CHAIN_CAP, CHAIN_WIDTH, force_chain_segments, packing_figure
from granular.figures.profile import convergence_figure, profile_figure
from granular.figures.response import load_by_depth_figure, response_profile_figure, structure_figure
from granular.figures.study import application_figure, bp_figure, knob_figure
from granular.figures.style import LABELS, WIDTH, WORDS, notice_figure

__all__ = [
    "CHAIN_CAP",
    "CHAIN_WIDTH",
    "LABELS",
    "WIDTH",
    "WORDS",
    "application_figure",
    "bp_figure",
    "convergence_figure",
    "force_chain_segments",
    "knob_figure",
    "load_by_depth_figure",
    "notice_figure",
    "packing_figure",
    "pdf_figure",
    "profile_figure",
    "response_profile_figure",
    "structure_figure",
]
