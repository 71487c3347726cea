"""``python -m vtdaf``: the ``vtdaf`` command line (:mod:`vtdaf.cli`)."""

import sys

from vtdaf.cli import main

sys.exit(main())
