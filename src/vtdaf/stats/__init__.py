"""The statistics: extreme-value fits of the DAF samples, the normalisation indices, the curve fits and
the predictor of paper Eqs. 13-27, the comparison with the paper and the sensitivity over readings.

May import: :mod:`vtdaf.paper`, :mod:`vtdaf.io` and :mod:`vtdaf.model`.  Nothing here imports
:mod:`vtdaf.inspection`, :mod:`vtdaf.figures` or the workflow glue.
"""
