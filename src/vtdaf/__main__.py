"""``python -m vtdaf``: the ``vtdaf`` command line (:mod:`vtdaf.cli`)."""

import sys

from vtdaf.cli import main

if __name__ == "__main__":  # not when imported (e.g. by the API reference's module walk)
    sys.exit(main())
