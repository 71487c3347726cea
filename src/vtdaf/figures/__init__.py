"""Figures: the only vtdaf package that imports matplotlib (Agg backend, no display needed).

Each function takes data already computed elsewhere and draws one figure; no science is done here beyond
evaluating the curves of :mod:`vtdaf.stats.predictor_curves` for drawing, unit conversion and the amplitude
spectrum of a time history for display.  One module per kind:

* :mod:`vtdaf.figures.reproduction`: the paper's Figs. 2-13, the design values against the empirical formulas
  and the (v, λ) surface;
* :mod:`vtdaf.figures.diagnosis`: the DAF's wavelengths and frequencies;
* :mod:`vtdaf.figures.sensitivity`: the readings of the paper against one another;
* :mod:`vtdaf.figures.record`, :mod:`vtdaf.figures.site`, :mod:`vtdaf.figures.calibration`: a measured record,
  a measured line, a calibration;
* :mod:`vtdaf.figures.validation`: the model against the field ranges of Table 4;
* :mod:`vtdaf.figures.common`: what they share, the one writer :func:`~vtdaf.figures.common.save`.

``path`` of every figure function is one file or a sequence of files, one per format, the format read off
the suffix (:data:`~vtdaf.figures.common.FORMATS`: ``.png``, and the vector formats ``.pdf`` and ``.svg``);
each lands atomically (:func:`vtdaf.io.atomic_write`) and the first path is returned.  The same data give the
same bytes: no date is written into a PDF or an SVG and the SVG's element ids are salted with a fixed string.
``path=None`` writes nothing and returns the open :class:`~matplotlib.figure.Figure` (to look at or test;
close it with ``matplotlib.pyplot.close``).
"""

import matplotlib

# before any submodule imports pyplot
matplotlib.use("Agg")
