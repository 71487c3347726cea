"""The rerun triggers of the workflow: every rule's input ``sources`` are the package files its script can run,
read from the import graph (vtdaf.workflow_imports), so that editing a module reruns the rules that import it,
and no other, whatever the module is called."""

import ast
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from vtdaf.workflow_imports import ImportGraph, script_sources

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "vtdaf"
SCRIPTS = ROOT / "workflow" / "scripts"
RULES = ROOT / "workflow" / "rules"

# The jobs of the runs (profile, model, dynamics, σ0, DAF): none may rerun for the statistics, the design desk,
# a measured line, the diagnosis or a figure.
RUN_SCRIPTS = ("irregularity.py", "model.py", "dynamics.py", "reference.py", "daf.py")
STUDY_SCRIPTS = ("fit.py", "combine_fits.py", "scatter.py", "normalisation.py", "residuals.py", "predictions.py",
                 "conditional.py", "influence_length.py", "table7.py", "surface_fidelity.py", "paper_comparison.py")


def _reach(package=PKG, scripts=SCRIPTS) -> dict[str, set[str]]:
    graph = ImportGraph(package)
    return {p.name: graph.reach(p) for p in sorted(Path(scripts).glob("*.py"))}


REACH = _reach()


def _users(reach: dict, module: str) -> set[str]:
    """The scripts that reach ``module`` or a module inside it (a package split into several)."""
    return {s for s, mods in reach.items() if any(m == module or m.startswith(module + ".") for m in mods)}


def _rule_blocks():
    for path in sorted(RULES.glob("*.smk")):
        for block in re.split(r"(?m)^(?=(?:rule|checkpoint|use rule) )", path.read_text())[1:]:
            yield path.name, block


def test_every_script_rule_declares_the_sources_of_its_own_script():
    checked = 0
    for path, block in _rule_blocks():
        script = re.search(r'^\s+script:\n\s+"\.\./scripts/([\w.]+)"', block, flags=re.M)
        if not script or "output:" not in block:  # an aggregate, or calibrated_grid (no output of its own)
            assert "sources_of(" not in block, block[:200]
            continue
        assert f'sources=sources_of("{script.group(1)}"),' in block, f"{path}: {block[:200]}"
        checked += 1
    assert checked >= 45
    # and no list of file names is left to keep up to date
    assert not re.search(r"_SOURCES\b|_layer\(", "".join(p.read_text() for p in RULES.glob("*.smk")))


def test_the_reader_is_light():
    """The Snakefile reads the graph before any rule runs: the standard library only."""
    heavy = {"numpy", "numba", "pandas", "yaml", "vtdaf.model", "vtdaf.workflow_support"}
    code = f"import sys; import vtdaf.workflow_imports; print(sorted({heavy!r} & set(sys.modules)))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr


def test_script_sources_are_the_files_of_the_reach_and_every_script_reaches_the_package():
    files = script_sources(SCRIPTS / "dynamics.py")
    assert files == sorted(files) and all(Path(f).is_file() and Path(f).is_relative_to(PKG) for f in files)
    assert {ImportGraph().module_name(f) for f in files} == REACH["dynamics.py"]
    assert all({"vtdaf", "vtdaf.io", "vtdaf.workflow_support"} <= mods for mods in REACH.values())


def test_a_module_no_script_imports_reruns_nothing(tmp_path):
    # the command line, and the graph reader itself
    for module in ("vtdaf.cli", "vtdaf.__main__", "vtdaf.workflow_imports", "vtdaf.figures.record"):
        assert not _users(REACH, module), module
    # a new module that imports half the package, imported by no script
    pkg = shutil.copytree(PKG, tmp_path / "vtdaf", ignore=shutil.ignore_patterns("__pycache__"))
    (pkg / "stats" / "stray.py").write_text("from vtdaf.model.simulate import build_model\n"
                                            "from vtdaf.stats import study\n")
    assert not _users(_reach(pkg), "vtdaf.stats.stray")


def test_the_physics_decides_what_reruns():
    """Editing the diagnosis, the DAF's wavelengths, a measured line, the design desk or a figure reruns no run;
    editing a measured line's module or a figure reruns no study."""
    for script in RUN_SCRIPTS:
        bad = sorted(m for m in REACH[script] if m.startswith(("vtdaf.stats", "vtdaf.inspection", "vtdaf.figures",
                                                                "vtdaf.calibration", "vtdaf.model.diagnosis",
                                                                "vtdaf.model.daf_wavelengths",
                                                                "vtdaf.model.critical_speed")))
        assert not bad, f"{script} reaches {bad}"
    for script in STUDY_SCRIPTS:
        bad = sorted(m for m in REACH[script]
                     if m.startswith(("vtdaf.figures", "vtdaf.inspection.site", "vtdaf.model.diagnosis",
                                      "vtdaf.stats.sensitivity", "vtdaf.calibration")))
        assert not bad, f"{script} reaches {bad}"
    # a figure module reruns its figures alone, the diagnosis its own rules (and the site's λ for the DAF)
    assert _users(REACH, "vtdaf.figures.site") == {"fig_site.py"}
    assert _users(REACH, "vtdaf.figures.diagnosis") == {"fig_diagnosis.py", "fig_daf_wavelengths.py"}
    diagnosis = _users(REACH, "vtdaf.model.diagnosis")
    assert "diagnosis_frequencies.py" in diagnosis
    assert diagnosis <= {"diagnosis_frequencies.py", "diagnosis_spectra.py", "daf_wavelengths.py",
                         "site_stretches.py"}
    assert _users(REACH, "vtdaf.inspection.site") == {"site_stretches.py", "site_dynamics.py", "site_fit.py",
                                                      "site_summary.py"}
    # a run job reaches the stepping and its own adapters, not the other stages' (workflow_support by name)
    assert {"vtdaf.model.kernels", "vtdaf.model.prepared", "vtdaf.model.profile_run"} <= REACH["dynamics.py"]
    assert "vtdaf.model.irregularity" not in REACH["dynamics.py"]
    assert "vtdaf.model.kernels" not in REACH["irregularity.py"]


def _rename(pkg: Path, scripts: Path, old: str, new: str) -> None:
    """Every ``old`` (a dotted module name) in the sources spelled ``new``, as sed would."""
    for path in [*pkg.rglob("*.py"), *scripts.glob("*.py")]:
        text = path.read_text()
        fixed = re.sub(rf"\b{re.escape(old)}\b(?![\w])", new, text)
        if fixed != text:
            path.write_text(fixed)


def _copy(tmp_path):
    pkg = shutil.copytree(PKG, tmp_path / "vtdaf", ignore=shutil.ignore_patterns("__pycache__"))
    return pkg, shutil.copytree(SCRIPTS, tmp_path / "scripts")


def test_a_renamed_module_reruns_the_rules_that_import_it(tmp_path):
    before = _users(REACH, "vtdaf.model.daf")
    assert {"daf.py", "site_dynamics.py", "irregularity.py"} & before == {"daf.py", "site_dynamics.py"}
    pkg, scripts = _copy(tmp_path)
    (pkg / "model" / "daf.py").rename(pkg / "model" / "daf_sample.py")
    _rename(pkg, scripts, "vtdaf.model.daf", "vtdaf.model.daf_sample")
    after = _reach(pkg, scripts)
    assert _users(after, "vtdaf.model.daf_sample") == before
    assert not _users(after, "vtdaf.model.daf")
    # and nothing else moved: every script reaches the same modules, the renamed one by its new name
    renamed = {s: {m.replace("vtdaf.model.daf_sample", "vtdaf.model.daf") for m in mods} for s, mods in after.items()}
    assert renamed == REACH


def test_a_module_made_a_package_reruns_the_same_rules(tmp_path):
    """model/daf.py as the package model/daf/ (its code in frames.py, re-exported by a relative import in its
    __init__), as the kernels and the diagnosis are split."""
    before = _users(REACH, "vtdaf.model.daf")
    pkg, scripts = _copy(tmp_path)
    source = pkg / "model" / "daf.py"
    body = ast.parse(source.read_text()).body
    names = sorted({n.name for n in body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
                   | {t.id for n in body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)})
    (pkg / "model" / "daf").mkdir()
    source.rename(pkg / "model" / "daf" / "frames.py")
    (pkg / "model" / "daf" / "__init__.py").write_text(f'"""The DAF."""\nfrom .frames import {", ".join(names)}\n')
    after = _reach(pkg, scripts)
    assert _users(after, "vtdaf.model.daf.frames") == before
    assert {s for s, mods in after.items() if "vtdaf.model.daf" in mods} == before


def _dynamic_modules(script: Path) -> set[str]:
    """The vtdaf modules in sys.modules after a script's module-level imports run (in a fresh interpreter)."""
    imports = [n for n in ast.parse(script.read_text()).body if isinstance(n, (ast.Import, ast.ImportFrom))]
    code = (ast.unparse(ast.Module(body=imports, type_ignores=[])) + "\nimport json, sys\n"
            "print(json.dumps(sorted(m for m in sys.modules if m == 'vtdaf' or m.startswith('vtdaf.'))))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return set(json.loads(r.stdout.splitlines()[-1]))


def _lazily_imported() -> set[str]:
    """Every vtdaf module some function of the package or of a script imports in its body."""
    out = set()
    for path in [*PKG.rglob("*.py"), *SCRIPTS.glob("*.py")]:
        for fn in ast.walk(ast.parse(path.read_text())):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(fn):
                    if isinstance(node, ast.ImportFrom) and node.module:
                        out |= {node.module, *(f"{node.module}.{a.name}" for a in node.names)}
                    elif isinstance(node, ast.Import):
                        out |= {a.name for a in node.names}
    return out


@pytest.mark.parametrize("script", ["dynamics.py", "site_dynamics.py"])
def test_the_graph_holds_what_python_imports(script):
    """Python's own import machinery on a real script: every module it loads is in the static reach, and the
    static reach has more only by what functions import in their bodies (and what those import in turn)."""
    dynamic, static = _dynamic_modules(SCRIPTS / script), REACH[script]
    assert dynamic <= static, sorted(dynamic - static)
    graph = ImportGraph(PKG)
    lazy = {m for m in _lazily_imported() if graph.module_file(m) is not None}
    through_lazy = set().union(*(graph.reach(graph.module_file(m)) for m in lazy))
    assert static - dynamic <= through_lazy, sorted(static - dynamic - through_lazy)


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
