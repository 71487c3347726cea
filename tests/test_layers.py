"""The package's layers hold: each room imports only the rooms below it, the workflow glue is a leaf, one
module holds matplotlib and one numba, and no two modules import each other (read from the sources)."""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "src" / "vtdaf"

#: Which rooms a room may import (besides itself).  "top" is vtdaf/__init__.py (the version).
ALLOWED = {
    "paper": set(),
    "top": set(),
    "tables": set(),
    "io": {"top", "tables"},
    "model": {"paper", "io", "top", "tables"},
    "stats": {"paper", "io", "top", "tables", "model"},
    "inspection": {"paper", "io", "top", "tables", "model", "stats"},
    "calibration": {"paper", "io", "top", "tables", "model", "stats", "inspection"},
    "figures": {"paper", "io", "top", "tables", "model", "stats", "inspection", "calibration"},
    "cli": {"paper", "io", "top", "tables", "model", "stats", "inspection", "calibration", "figures", "config",
            "process_exit"},
    "__main__": {"cli"},
    "config": {"paper", "io", "top", "tables", "model", "stats", "inspection", "calibration"},
    "workflow_support": {"paper", "io", "top", "tables", "model", "stats", "inspection", "calibration", "figures",
                         "config", "process_exit", "job_server"},
    "workflow_imports": set(),
    "job_server": {"top", "model"},
    "workflow_scheduler": set(),
    "process_exit": set(),
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _room(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return "top"
    return parts[1]


def _imports(path: Path) -> set[str]:
    """Every vtdaf module a source imports, at module level or inside a function."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "vtdaf"}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "vtdaf":
            assert node.level == 0, f"{path}: relative import"
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                out.add(sub if (PKG.parent / Path(*sub.split("."))).with_suffix(".py").exists()
                        or (PKG.parent / Path(*sub.split(".")) / "__init__.py").exists() else node.module)
    return out


SOURCES = sorted(PKG.rglob("*.py"))
GRAPH = {_module_name(p): _imports(p) for p in SOURCES}


def _third_party(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def test_the_package_has_its_rooms():
    rooms = {_room(m) for m in GRAPH}
    assert {"model", "stats", "inspection", "paper", "io", "figures", "cli", "workflow_support"} <= rooms
    assert len(GRAPH) >= 30


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_each_module_imports_only_the_rooms_below_it(module):
    room = _room(module)
    allowed = ALLOWED[room] | {room}
    bad = sorted(m for m in GRAPH[module] if _room(m) not in allowed)
    assert not bad, f"{module} ({room}) imports {bad}; {room} may import {sorted(allowed)}"


def test_no_library_module_imports_the_workflow_glue_or_the_command_line():
    users = sorted(m for m, deps in GRAPH.items()
                   if {"vtdaf.workflow_support", "vtdaf.cli"} & deps and m not in ("vtdaf.__main__",))
    assert users == []


def test_no_two_modules_import_each_other():
    cycles = sorted((a, b) for a, deps in GRAPH.items() for b in deps if b in GRAPH and a in GRAPH[b] and a < b)
    assert cycles == []


def test_matplotlib_lives_in_figures_and_numba_in_the_kernels():
    """numba is imported by two modules, the kernels' cache (vtdaf.model.kernels.cache: ``cached_njit``) and
    what that cache loads the FFT library with (vtdaf.model.kernels.native_fft: numba's runtime API handed to
    the library), and ``cached_njit`` is used inside the kernels package alone."""
    mpl = sorted(_module_name(p) for p in SOURCES if "matplotlib" in _third_party(p))
    jit = sorted(_module_name(p) for p in SOURCES if "numba" in _third_party(p))
    assert mpl and all(m == "vtdaf.figures" or m.startswith("vtdaf.figures.") for m in mpl)
    assert jit == ["vtdaf.model.kernels.cache", "vtdaf.model.kernels.native_fft"]
    users = sorted(m for m, deps in GRAPH.items() if "vtdaf.model.kernels.cache" in deps)
    assert users and all(m.startswith("vtdaf.model.kernels.") for m in users), users


def test_the_kernels_read_nothing_from_outside_their_package():
    """The kernels' cache is keyed on the files of their package (vtdaf.model.kernels.cache), so a value the
    compiled code read from another vtdaf module would be frozen into it unseen; and their layout, which every
    caller of a kernel reads, is pure Python."""
    kernels = {m: deps for m, deps in GRAPH.items() if m.startswith("vtdaf.model.kernels.")}
    assert {"vtdaf.model.kernels.layout", "vtdaf.model.kernels.explicit",
            "vtdaf.model.kernels.quasi_static_track"} <= set(kernels)
    outside = sorted((m, d) for m, deps in kernels.items() for d in deps if not d.startswith("vtdaf.model.kernels."))
    assert outside == []
    assert GRAPH["vtdaf.model.kernels.layout"] == set()
    assert _third_party(PKG / "model" / "kernels" / "layout.py") <= {"__future__", "typing", "numpy"}


def test_paper_imports_nothing_but_the_standard_library():
    assert _third_party(PKG / "paper.py") <= {"__future__"}
