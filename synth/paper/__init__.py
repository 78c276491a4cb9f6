"""The report generator: the study's sections 4–7 regenerated on our model (``synth paper``).

``build_paper(output="paper", mode="quick")`` loads the plant (default: the shipped
GSX-R1000 artefact through :func:`synth.design.plant_source.load_plant`, whose frequency
responses are cached on disk), runs the plan of sections (:data:`synth.paper.report.PLAN`,
one module each in :mod:`synth.paper.sections`) and writes ``report.md``,
``results.json``, ``figures/*.png``, ``tables/*.md|csv``, ``networks/`` and ``search/``.

Modules: :mod:`~synth.paper.settings` (work per mode), :mod:`~synth.paper.context`
(what sections share), :mod:`~synth.paper.tables` (Markdown/CSV tables and number
format), :mod:`~synth.paper.plant_figures` (Figs 5–10 from any grid),
:mod:`~synth.paper.findings` (the study's findings checked on our numbers),
:mod:`~synth.paper.report` (plan, run, write).
"""

from synth.paper.build import build_paper, describe_plant
from synth.paper.report import PLAN, PaperResult
from synth.paper.settings import MODES, PaperSettings, settings_for

__all__ = ["build_paper", "describe_plant", "PaperResult", "PaperSettings", "settings_for",
           "MODES", "PLAN"]
