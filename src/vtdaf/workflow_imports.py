"""Which package sources a workflow script can run: the rerun triggers of a Snakemake rule.

A ``script:`` job reruns when its script changes, not when the vtdaf code it imports does, so every rule
declares as input the package files its script reaches (:func:`script_sources`, called from
``workflow/rules/common.smk``).  They are read from the sources with :mod:`ast`, never imported, and follow
the code, not lists of file names: a module renamed or split is followed by the rules that import it.

The unit is a module's top-level definition, because that is what Python runs:

* importing a module runs its module-level code: its module-level imports (and the modules they import,
  and so on), the package ``__init__`` files above it, decorators and default values, class bodies;
* a function's body (or a class's methods) runs only when it is called, so the imports inside it count when
  the definition is reached: from a name a script takes (``from vtdaf.x import f``, or ``ws.f`` after
  ``from vtdaf import workflow_support as ws``), and from there through every module-level name that
  definition refers to, in its own module or imported.

So a script calling ``ws.start_script`` reaches the modules workflow_support imports at module level, not
those its stage adapters import inside their bodies, while the script calling ``ws.scenario_run`` also
reaches the run's modules.  The reading errs towards too much, never too little: a name that may be a local
variable counts as the definition it spells; a whole class counts when it is named; a module used as a value
(passed, returned, given to ``getattr``, star-imported) counts whole; ``globals()``, ``vars()``, ``eval`` and
``exec`` make their module count whole; ``importlib.import_module`` of a computed name counts every module of
the package it is in.  A definition under a decorator that vtdaf itself defines counts as module-level code,
since such a decorator may register it (``register_spectrum``, ``register_vehicle``) to be called by name
later; third-party decorators (``dataclass``, ``njit``, ``lru_cache``) are taken not to.

Standard library only, no vtdaf import: the Snakefile calls it before any rule runs.
"""

from __future__ import annotations

import ast
from functools import lru_cache
from pathlib import Path

#: The vtdaf package directory of this source (``src/vtdaf``).
PACKAGE = Path(__file__).resolve().parent

_DYNAMIC_SELF = frozenset({"globals", "vars", "locals", "eval", "exec"})
_IMPORT_CALLS = frozenset({"import_module", "__import__"})
_DEFS = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)
_WHOLE = "*"  # a module's every definition
_BODY = None  # a module's module-level code


class _Module:
    """One parsed source: its top-level definitions, its module-level code and the names its module-level
    imports bind."""

    def __init__(self, name: str, path: Path, package: str):
        self.name, self.path, self.package = name, path, package  # package: where its relative imports start
        self.tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        self.defs: dict[str, list[ast.AST]] = {}
        self.body: list[ast.AST] = []
        self.aliases: dict[str, set[tuple]] = {}


class ImportGraph:
    """The import graph of the package at ``package`` (a directory holding ``__init__.py``), by definition.

    :meth:`reach` is the set of package modules a script (or any source) can run, :meth:`sources` their
    files.  Modules are named as Python names them, the package directory's name first
    (``vtdaf.model.kernels`` is ``vtdaf/model/kernels.py`` or ``vtdaf/model/kernels/__init__.py``)."""

    def __init__(self, package: str | Path = PACKAGE):
        self.package = Path(package).resolve()
        self.root = self.package.parent
        self.top = self.package.name
        self._modules: dict[str, _Module] = {}
        self._files: dict[str, Path | None] = {}
        self._next: dict[tuple, frozenset] = {}

    # --- modules ------------------------------------------------------------------------------------------

    def module_file(self, name: str) -> Path | None:
        """The source of module ``name`` in the package, or None (not a vtdaf module, or no such file)."""
        if name not in self._files:
            parts = name.split(".")
            base = self.root.joinpath(*parts) if parts[0] == self.top and all(parts) else None
            self._files[name] = next((p for p in (base / "__init__.py", base.with_suffix(".py")) if p.is_file()),
                                     None) if base else None
        return self._files[name]

    def module_name(self, path: str | Path) -> str:
        """The dotted name of a package source."""
        parts = list(Path(path).resolve().relative_to(self.root).with_suffix("").parts)
        return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)

    def _module(self, name: str) -> _Module:
        if name not in self._modules:
            path = self.module_file(name)
            if path is None:  # a script, by its path
                path, package = Path(name), ""
            else:
                package = name if path.name == "__init__.py" else name.rpartition(".")[0]
            self._modules[name] = self._parse(_Module(name, path, package))
        return self._modules[name]

    def _parse(self, mod: _Module) -> _Module:
        """Split a module into its definitions and the code its import runs."""
        top = [*_runtime(mod.tree.body)]
        mod.aliases = self._bindings(mod, top, shallow=True)
        local = {n.name for n in top if isinstance(n, _DEFS)}
        for node in top:
            if isinstance(node, _DEFS) and node.name not in ("__getattr__", "__dir__") \
                    and not any(self._is_ours(mod, local, d) for d in node.decorator_list):
                mod.defs.setdefault(node.name, []).append(node)
                mod.body.extend(_import_time_parts(node))
            else:  # module-level code, a registered definition, or a module __getattr__ (PEP 562)
                mod.body.append(node)
        lazy = any(isinstance(n, ast.ImportFrom) and n.module == "__future__" and
                   any(a.name == "annotations" for a in n.names) for n in top)
        if not lazy:  # annotations outside function bodies are evaluated when the module is imported
            mod.body.extend(_signature_annotations(top))
        return mod

    @staticmethod
    def _is_ours(mod: _Module, local: set[str], decorator: ast.AST) -> bool:
        """Whether a decorator is vtdaf's own: defined in this module or imported from the package."""
        while isinstance(decorator, (ast.Call, ast.Attribute)):
            decorator = decorator.func if isinstance(decorator, ast.Call) else decorator.value
        if not isinstance(decorator, ast.Name):
            return True  # nothing we can name: it may register
        return decorator.id in mod.aliases or decorator.id in local

    # --- imports ------------------------------------------------------------------------------------------

    def _absolute(self, mod: _Module, node: ast.ImportFrom) -> str | None:
        """The absolute name of the module an ``from ... import`` reads."""
        if not node.level:
            return node.module
        parts = mod.package.split(".") if mod.package else []
        if node.level - 1 >= len(parts):
            raise ImportError(f"{mod.path}:{node.lineno}: relative import beyond the top-level package")
        base = parts[:len(parts) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))

    def _bindings(self, mod: _Module, nodes, shallow=False) -> dict[str, set[tuple]]:
        """The names the vtdaf imports among ``nodes`` bind (``shallow``: not those in function bodies)."""
        out: dict[str, set[tuple]] = {}
        for node in _walk(nodes, shallow):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                self._bind(mod, node, out, set())
        return out

    def _bind(self, mod: _Module, node, out: dict, units: set) -> None:
        """The names one import statement binds, each to ("module", M) or ("name", M, attr), into ``out``;
        the units the import itself runs into ``units``."""
        if isinstance(node, ast.Import):
            for a in node.names:
                if self.module_file(a.name) is not None:
                    units |= self._imported(a.name)
                    name = a.asname or a.name.split(".")[0]
                    out.setdefault(name, set()).add(("module", a.name if a.asname else name))
            return
        base = self._absolute(mod, node)
        if base is None or self.module_file(base) is None:
            return
        units |= self._imported(base)
        for a in node.names:
            sub = f"{base}.{a.name}"
            if a.name == "*":
                units.add((base, _WHOLE))
            elif self.module_file(sub) is not None:  # a submodule
                units |= self._imported(sub)
                out.setdefault(a.asname or a.name, set()).add(("module", sub))
            else:
                out.setdefault(a.asname or a.name, set()).add(("name", base, a.name))

    def _imported(self, name: str) -> set:
        """Importing ``a.b.c`` runs the module-level code of a, a.b and a.b.c."""
        parts = name.split(".")
        return {(".".join(parts[:k]), _BODY) for k in range(1, len(parts) + 1)
                if self.module_file(".".join(parts[:k])) is not None}

    # --- what a unit runs ---------------------------------------------------------------------------------

    def _refs(self, mod: _Module, nodes) -> set:
        """The units that code ``nodes`` of module ``mod`` can run: its imports, the names it uses."""
        units: set = set()
        aliases = {k: set(v) for k, v in mod.aliases.items()}
        used: list[tuple[str, tuple]] = []  # (name, attributes read off it), resolved once every import is bound
        todo = list(nodes)
        while todo:
            node = todo.pop()
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                self._bind(mod, node, aliases, units)
            elif isinstance(node, ast.Attribute):
                attrs, base = [], node
                while isinstance(base, ast.Attribute):
                    attrs.append(base.attr)
                    base = base.value
                if isinstance(base, ast.Name):
                    used.append((base.id, tuple(attrs[::-1])))
                    continue
            elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load):
                used.append((node.id, ()))
            elif isinstance(node, (ast.arg, ast.AnnAssign, ast.FunctionDef, ast.AsyncFunctionDef)):
                # an annotation runs no code of its own: skipped (see _signature_annotations)
                todo.extend(c for c in ast.iter_child_nodes(node)
                            if c is not getattr(node, "annotation", None) and c is not getattr(node, "returns", None))
                continue
            elif isinstance(node, ast.If) and _is_type_checking(node.test):
                todo.extend(node.orelse)
                continue
            elif isinstance(node, ast.Call):
                func = node.func
                called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
                if called in _IMPORT_CALLS and node.args:
                    arg = node.args[0]
                    if isinstance(arg, ast.Constant):
                        if isinstance(arg.value, str) and self.module_file(arg.value) is not None:
                            units |= {(arg.value, _WHOLE), *self._imported(arg.value)}
                    else:  # a computed name: any module of the package this one is in
                        units |= self._every_module_under(mod.package or self.top)
            todo.extend(ast.iter_child_nodes(node))

        for name, attrs in used:
            for binding in aliases.get(name, ()):
                units.add(self._target(binding, attrs, units))
            if name in mod.defs:
                units.add((mod.name, name))
            if name in _DYNAMIC_SELF:
                units.add((mod.name, _WHOLE))
        return units

    def _target(self, binding: tuple, attrs: tuple, units: set) -> tuple:
        """The unit a bound name names, followed by the attributes ``attrs`` read off it: a module used as a
        value (no attribute left) counts whole."""
        if binding[0] == "name":
            return (binding[1], binding[2])
        module, k = binding[1], 0
        while k < len(attrs) and self.module_file(f"{module}.{attrs[k]}") is not None:
            module, k = f"{module}.{attrs[k]}", k + 1
        units |= self._imported(module)
        return (module, attrs[k]) if k < len(attrs) else (module, _WHOLE)

    def _every_module_under(self, package: str) -> set:
        path = self.module_file(package)
        return {(self.module_name(p), _WHOLE) for p in path.parent.rglob("*.py")} if path else set()

    def _runs(self, unit) -> frozenset:
        """The units that running ``unit`` runs next (its module's import included)."""
        if unit not in self._next:
            self._next[unit] = frozenset(self._step(unit))
        return self._next[unit]

    def _step(self, unit) -> set:
        name, what = unit
        mod = self._module(name)
        if what is _BODY:
            return self._refs(mod, mod.body) | (self._imported(name) if mod.package else set())
        if what == _WHOLE:
            return {(name, _BODY)} | {(name, d) for d in mod.defs}
        if what in mod.defs:
            return {(name, _BODY)} | self._refs(mod, mod.defs[what])
        # a name no definition binds: an imported one (re-exported, followed), or module-level data
        follow = self._refs(mod, [ast.Name(id=what, ctx=ast.Load())]) if what in mod.aliases else set()
        return {(name, _BODY)} | follow

    def reach(self, script: str | Path) -> set[str]:
        """Every package module that ``script`` (a workflow script, or any source) can run, by dotted name."""
        path = Path(script).resolve()
        start = (self.module_name(path) if path.is_relative_to(self.package) else str(path), _WHOLE)
        seen, todo = set(), [start]
        while todo:
            unit = todo.pop()
            if unit not in seen:
                seen.add(unit)
                todo.extend(self._runs(unit) - seen)
        return {name for name, _ in seen if self.module_file(name) is not None}

    def sources(self, script: str | Path) -> list[str]:
        """The package files ``script`` can run, sorted (the script itself not among them)."""
        files = {str(self.module_file(m)) for m in self.reach(script)}
        files.discard(str(Path(script).resolve()))
        return sorted(files)


def _import_time_parts(node) -> list[ast.AST]:
    """What defining a function or class runs: its decorators and default values, and a class's bases and
    the statements of its body (with its methods' decorators and defaults), not the functions' bodies."""
    parts = list(node.decorator_list)
    if isinstance(node, ast.ClassDef):
        parts += [*node.bases, *(k.value for k in node.keywords)]
        for stmt in node.body:
            if isinstance(stmt, _DEFS):
                parts += _import_time_parts(stmt)
            else:
                parts.append(stmt)
    else:
        parts += [*node.args.defaults, *(d for d in node.args.kw_defaults if d is not None)]
    return parts


def _signature_annotations(top) -> list[ast.AST]:
    """The annotations that defining ``top`` (a module's statements) evaluates: of its functions' and methods'
    signatures, and of the variables of the module and its classes, not of any function body's variables."""
    out, todo = [], list(top)
    while todo:
        node = todo.pop()
        if isinstance(node, ast.AnnAssign):
            out.append(node.annotation)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            a = node.args
            out += [x.annotation for x in (*a.posonlyargs, *a.args, *a.kwonlyargs, a.vararg, a.kwarg)
                    if x is not None and x.annotation is not None]
            out += [node.returns] if node.returns is not None else []
        elif isinstance(node, ast.ClassDef):
            todo.extend(node.body)
        elif isinstance(node, (ast.If, ast.Try, ast.With)):
            todo.extend(_runtime(ast.iter_child_nodes(node)))
    return out


def _is_type_checking(test: ast.AST) -> bool:
    """``TYPE_CHECKING`` or ``typing.TYPE_CHECKING``: false when the code runs."""
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or \
        (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _runtime(statements):
    """``statements`` without the blocks under ``if TYPE_CHECKING:`` (their ``else:`` kept)."""
    for node in statements:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            yield from _runtime(node.orelse)
        else:
            yield node


def _walk(nodes, shallow: bool):
    """Every node under ``nodes``; ``shallow``: not into the bodies of functions and classes."""
    todo = list(nodes)
    while todo:
        node = todo.pop()
        yield node
        if shallow and isinstance(node, (*_DEFS, ast.Lambda)):
            continue
        todo.extend(ast.iter_child_nodes(node))


@lru_cache(maxsize=8)
def _graph(package: str) -> ImportGraph:
    return ImportGraph(package)


def script_sources(script: str | Path, package: str | Path = PACKAGE) -> list[str]:
    """The package files (absolute paths, sorted) that a workflow script can run: the sources a rule running
    ``script`` declares as input, so that editing any of them reruns it, and editing any other reruns nothing.
    One reading per package and process: the Snakefile's.
    """
    return _graph(str(Path(package).resolve())).sources(script)
