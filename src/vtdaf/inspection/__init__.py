"""Track inspection and design: track-quality measures of a profile, the management values of paper
Table 7, the design DAF of a line and the empirical factors of the codes.

May import: :mod:`vtdaf.paper`, :mod:`vtdaf.io`, :mod:`vtdaf.model` and :mod:`vtdaf.stats`.  Nothing here
imports :mod:`vtdaf.figures` or the workflow glue.
"""
