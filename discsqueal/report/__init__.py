"""Self-contained HTML reports (``--report FILE.html``): the verdict first, then the inputs and the evidence.

One file an engineer can forward: every figure is inline (base64 PNG), there
is no script, no stylesheet and no font from the network, and the page opens
offline.  The HTML comes from Jinja2 templates (package data in
``templates/``), never from string concatenation; the numbers come from the
result objects of :mod:`discsqueal.analysis` and :mod:`discsqueal.study`, the
figures from :mod:`discsqueal.plotting`.

- :func:`analysis_report` -- ``discsqueal analyse``: verdict, inputs as
  written (units included) with a drawing of the disc, doublet table,
  mode shapes of the doublets in the band, stability evidence (exponents with
  their errors, critical friction, the mode-count ladder), versions and the
  command line;
- :func:`study_report` -- ``discsqueal study``: P(unstable) per doublet with
  its interval, distributions, heatmaps of 2-D sweeps, sensitivity with its
  significance band;
- :func:`comparison_report` -- ``discsqueal compare``: two discs side by side;
- :func:`reproduction_report` -- ``discsqueal reproduce``;
- :func:`write_report` writes one atomically.

:mod:`discsqueal.report.browser` renders a report in headless Chromium
(screenshot, console errors, requests) for the tests and the documentation.
"""

from .html import (analysis_report, comparison_report, input_rows, reproduction_report, study_report, versions,
                   write_report)

__all__ = ["analysis_report", "comparison_report", "input_rows", "reproduction_report", "study_report", "versions",
           "write_report"]
