"""REPORT.md of ``boomplan reproduce``: our figures beside the paper's, for a boom engineer.

Everything the report states about results is computed from the JSON document
of :meth:`boomplan.paper.experiments.Reproduction.as_dict` (verdicts from
:mod:`boomplan.paper.claims`); the fixed text describes the set-up and how the
paper's ambiguous points were read.

Modules:

* ``data``: the JSON document read into typed records (:class:`ReportData`);
  the sections read these, never the raw dicts.
* ``text``: number formats and markdown tables.
* one module per section: ``header`` (title, set-up, verdicts), ``tables``
  (Tables 2 and 3), ``physical``, ``accumulation`` (where E1 and E2
  accumulate), ``readings`` (AWNI's direction and boundary readings), ``sweep``
  (Figs. 4/5), ``setup`` (what differs from the paper), ``figures``.
* ``render``: :data:`SECTIONS` in order, :func:`render_report`, :func:`write_report`.

Adding a section: write a function ``(ReportData) -> list[str]`` (markdown
lines; an empty list leaves the section out) in a module of its own, and put it
in :data:`boomplan.paper.report.render.SECTIONS` where it belongs. A figure the
JSON gains (a new key of a run, e.g. a second timing) becomes readable by
adding a field of the same name, with a default, to the record in ``data``
(:class:`Run` for a plan, :class:`SweepPoint`, :class:`Settings`, …).
"""

from boomplan.paper.report.data import ReportData
from boomplan.paper.report.render import SECTIONS, render_report, write_report

__all__ = ["SECTIONS", "ReportData", "render_report", "write_report"]
