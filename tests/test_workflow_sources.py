"""The import graph of vtdaf.workflow_imports on small packages of its own: what a script can run."""

import subprocess
import sys
from pathlib import Path

from vtdaf.workflow_imports import ImportGraph


def test_the_reader_is_light():
    """The Snakefile reads the graph before any rule runs: the standard library only."""
    heavy = {"numpy", "numba", "pandas", "yaml", "vtdaf.model", "vtdaf.workflow_support"}
    code = f"import sys; import vtdaf.workflow_imports; print(sorted({heavy!r} & set(sys.modules)))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr


# --- the reading on small packages of its own ------------------------------------------------------------

def _package(tmp_path, files: dict[str, str]) -> ImportGraph:
    for rel, text in files.items():
        path = tmp_path / "vtdaf" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    for d in (tmp_path / "vtdaf").rglob("*"):
        if d.is_dir() and not (d / "__init__.py").exists():
            (d / "__init__.py").write_text("")
    (tmp_path / "vtdaf" / "__init__.py").touch()
    return ImportGraph(tmp_path / "vtdaf")


def _script(tmp_path, text: str) -> Path:
    """A script file of its own for ``text`` (a graph reads each file once)."""
    path = tmp_path / f"script{len(list(tmp_path.glob('script*.py')))}.py"
    path.write_text(text)
    return path


def test_a_function_body_counts_when_the_function_is_used(tmp_path):
    g = _package(tmp_path, {
        "glue.py": "from vtdaf import light\n\n"
                   "def start():\n    return light.X\n\n"
                   "def run():\n    from vtdaf.heavy import step\n    return helper() + step()\n\n"
                   "def helper():\n    from vtdaf import other\n    return other.Y\n",
        "light.py": "X = 1\n",
        "heavy.py": "def step():\n    return 2\n",
        "other.py": "Y = 3\n",
    })
    assert g.reach(_script(tmp_path, "from vtdaf import glue as ws\nws.start()\n")) == {
        "vtdaf", "vtdaf.glue", "vtdaf.light"}
    # run() imports heavy in its body and calls helper(), which imports other
    assert g.reach(_script(tmp_path, "from vtdaf import glue as ws\nws.run()\n")) == {
        "vtdaf", "vtdaf.glue", "vtdaf.light", "vtdaf.heavy", "vtdaf.other"}
    assert g.reach(_script(tmp_path, "from vtdaf.glue import run\nrun()\n")) >= {"vtdaf.heavy", "vtdaf.other"}
    # a name imported and never used runs nothing
    assert "vtdaf.heavy" not in g.reach(_script(tmp_path, "from vtdaf.glue import run\n"))
    # a module used as a value, or star-imported, counts whole
    assert "vtdaf.heavy" in g.reach(_script(tmp_path, "from vtdaf import glue as ws\nprint(ws)\n"))
    assert "vtdaf.heavy" in g.reach(_script(tmp_path, "from vtdaf.glue import *\n"))
    assert "vtdaf.heavy" in g.reach(_script(tmp_path, "from vtdaf import glue as ws\ngetattr(ws, 'run')()\n"))


def test_packages_relative_imports_registries_and_type_checking(tmp_path):
    g = _package(tmp_path, {
        "model/kernels/__init__.py": "from .explicit import step\nfrom . import implicit\n",
        "model/kernels/explicit.py": "from ..params import P\n\ndef step():\n    return P\n",
        "model/kernels/implicit.py": "def solve():\n    from vtdaf.model import lu\n    return lu\n",
        "model/params.py": "from typing import TYPE_CHECKING\n"
                           "if TYPE_CHECKING:\n    from vtdaf.model import lu\nP = 1\n",
        "model/lu.py": "",
        "model/spectra.py": "REG = {}\n\ndef register(f):\n    REG[f.__name__] = f\n    return f\n\n"
                            "@register\ndef table3():\n    from vtdaf.model import lu\n    return lu\n",
    })
    # the package's __init__ runs its submodules' imports; step is followed to explicit (relative, two levels)
    assert g.reach(_script(tmp_path, "from vtdaf.model.kernels import step\n")) == {
        "vtdaf", "vtdaf.model", "vtdaf.model.kernels", "vtdaf.model.kernels.explicit",
        "vtdaf.model.kernels.implicit", "vtdaf.model.params"}
    solve = "from vtdaf.model.kernels import implicit\nimplicit.solve()\n"
    assert "vtdaf.model.lu" in g.reach(_script(tmp_path, solve))
    # a function registered by a vtdaf decorator may be called by name: its body counts with its module
    assert "vtdaf.model.lu" in g.reach(_script(tmp_path, "import vtdaf.model.spectra\n"))
    # the import under TYPE_CHECKING never runs
    assert "vtdaf.model.lu" not in g.reach(_script(tmp_path, "from vtdaf.model.params import P\n"))
