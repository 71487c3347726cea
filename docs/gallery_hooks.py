"""A hook of the gallery (docs/conf.py, ``sphinx_gallery_conf``), in a module of its own so that Sphinx can
cache the configuration that names it (a function defined in conf.py cannot be pickled)."""

import builtins
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def example_file(gallery_conf, fname, when):
    """The examples find the repository from their own path (``Path(__file__)``), as a script run from any
    folder does.  sphinx-gallery gives an example no ``__file__`` (its notebooks would have none), so it is
    lent as a builtin while an executed example runs; the executed ones are all in examples/ itself."""
    if when == "before" and fname is not None:
        builtins.__file__ = str(EXAMPLES / Path(fname).name)
    elif hasattr(builtins, "__file__"):
        del builtins.__file__
