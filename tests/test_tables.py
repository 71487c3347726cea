"""vtdaf.tables: the one declaration of every table kind, its columns, units, keys and place, and what the
writers, readers, rules and the guide take from it."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from vtdaf import io, tables
from vtdaf.tables import TABLES, Family, Table

ROOT = Path(__file__).resolve().parents[1]
CODE = [p for d in ("src/vtdaf", "workflow", "tests", "examples", "benchmarks") for p in (ROOT / d).rglob("*")
        if p.suffix in (".py", ".smk") and p.name != "tables.py"] + [ROOT / "Snakefile"]


def test_the_contract_is_complete_and_consistent():
    assert len(TABLES) == len({t.kind for t in TABLES.values()}) >= 40
    for name, t in vars(tables).items():
        if isinstance(t, Table):
            assert name == t.kind.upper(), (name, t.kind)  # tables.DAF is the "daf" table
    for t in TABLES.values():
        assert t.doc and t.columns or t.families, t.kind
        assert set(t.keys) <= set(t.columns)
        # a unit on every column; names that end in a unit carry it
        for c, u in t.columns.items():
            assert u, (t.kind, c)
            for suffix, unit in (("_Pa", "Pa"), ("_kmh", "km/h"), ("_Hz", "Hz"), ("_mm", "mm"), ("_N", "N")):
                if c.endswith(suffix):
                    assert u == unit or u.endswith("/" + unit), (t.kind, c, u)
        if t.path is not None:
            assert t.path.endswith(".parquet") and not t.path.startswith(("/", "results"))


def test_families_and_paths():
    h = tables.HISTORY
    assert h.units_for(["t_s", "f12_scc_stress_Pa", "f3_base_acc_m_s2"]) == {
        "t_s": "s", "f12_scc_stress_Pa": "Pa", "f3_base_acc_m_s2": "m/s^2"}
    with pytest.raises(KeyError, match="history: column.s. f12_stress are not declared"):
        h.units_for(["t_s", "f12_stress"])
    assert tables.PEAKS.unit_of("peak_car3_rear_Pa") == "Pa" and tables.PEAKS.unit_of("peak_car3_Pa") is None
    assert tables.DAF.unit_of("car") == "-"  # a train's DAF table adds the car
    assert tables.PEAKS.under() == "results/runs/v{v}_lam{lam}_s{seed}.parquet"
    assert tables.PEAKS.under("out", v="400", lam="0.632", seed=0) == "out/runs/v400_lam0.632_s0.parquet"
    assert tables.SITE_FITS.under(record="line7") == "results/site/line7/fits.parquet"
    assert tables.PEAKS.folder == "runs"
    # a scenario's place is its file stem of vtdaf.model.naming, the name the rest of the code gives it
    from vtdaf.model.naming import number_name, scenario_id

    for t in (tables.PEAKS, tables.DAF, tables.HISTORY, tables.FIT):
        got = t.under("r", v=number_name(87.5), lam=number_name(0.99), seed=3)
        assert got == f"r/{t.folder}/{scenario_id(87.5, 0.99, 3)}.parquet"
    with pytest.raises(ValueError, match="no place in the results folder"):
        tables.RECORD_PSD.under()
    with pytest.raises(ValueError, match="key column"):
        Table("bad", "-", {"a": "-"}, keys=("b",))
    with pytest.raises(KeyError, match="no table of kind 'nope'; the kinds are"):
        tables.of_kind("nope")
    assert Table("t", "-", {}, families=(Family(r"x\d", "m", "-"),)).units_for(["x1"]) == {"x1": "m"}


def test_writers_take_the_units_from_the_contract_and_refuse_what_it_does_not_declare(tmp_path):
    df = pd.DataFrame({"fastener": [0, 1], "x_m": [0.0, 0.63], "peak_front_Pa": [2e4, 2.1e4],
                       "peak_rear_Pa": [2e4, 2.2e4]})
    p = io.write_table(df, tmp_path / "r.parquet", tables.REFERENCE)
    assert io.read_units(p) == {"fastener": "-", "x_m": "m", "peak_front_Pa": "Pa", "peak_rear_Pa": "Pa"}
    assert io.read_metadata(p)["kind"] == "reference"
    with pytest.raises(io.TableError, match="expected a 'daf' table, found 'reference'"):
        io.read_table(p, tables.DAF)
    assert io.read_table(p, "reference").equals(df)  # a user may name the kind
    with pytest.raises(io.TableError, match="no table of kind 'refrence'"):
        io.read_table(p, "refrence")
    with pytest.raises(io.TableError, match="reference: column.s. extra_Pa are not declared"):
        io.write_table(df.assign(extra_Pa=1.0), tmp_path / "s.parquet", tables.REFERENCE)
    assert not (tmp_path / "s.parquet").exists()
    text = io.describe_table(p)
    assert "keys: fastener" in text and tables.REFERENCE.doc in text and "(not declared)" not in text


def _string_literals(path: Path) -> list[str]:
    try:
        tree = ast.parse(path.read_text())
    except SyntaxError:  # a Snakemake file: its strings by a regular expression
        return re.findall(r'"([^"\n]*)"', path.read_text())
    return [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)]


def test_no_table_is_written_or_read_by_a_kind_string():
    """Every writer and reader names the table by its declaration (``io.write_table(df, path, tables.DAF)``):
    no call passes a ``kind=`` or ``units=`` of its own."""
    found = []
    for p in CODE:
        try:
            tree = ast.parse(p.read_text())
        except SyntaxError:  # a Snakemake file
            found += [(str(p.relative_to(ROOT)), m) for m in re.findall(r"(?:read|write)_(?:table|columns)\([^)]*kind=", p.read_text())]
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) in (
                    "read_table", "read_columns", "write_table", "write_columns"):
                found += [(str(p.relative_to(ROOT)), node.lineno, k.arg) for k in node.keywords
                          if k.arg in ("kind", "units")]
    assert found == []


def test_no_results_path_of_the_contract_is_typed_outside_it():
    """No place of the contract is typed as a string in the code, the rules or the command line (a test may
    type the path it checks)."""
    paths = {t.path for t in TABLES.values() if t.path}
    found = []
    for p in CODE:
        if p.relative_to(ROOT).parts[0] == "tests":
            continue
        found += [(str(p.relative_to(ROOT)), s) for s in _string_literals(p)
                  if any(s.endswith(path) and "{" not in path for path in paths)]
    assert found == []


def test_no_module_defines_a_units_dict():
    found = []
    for p in (ROOT / "src" / "vtdaf").rglob("*.py"):
        for node in ast.parse(p.read_text()).body:
            targets = node.targets if isinstance(node, ast.Assign) else [getattr(node, "target", None)]
            found += [f"{p.name}:{t.id}" for t in targets if isinstance(t, ast.Name) and t.id.endswith("_UNITS")]
    assert found == []


def test_the_guide_lists_every_table():
    r = subprocess.run([sys.executable, "-c", "from vtdaf import tables; print(tables.markdown())"],
                       capture_output=True, text=True, check=True)
    md = r.stdout
    assert md.count("\n## `") + md.startswith("## `") == len(TABLES)
    assert "| `sigma_d_Pa` | Pa |" in md and "`results/daf/v{v}_lam{lam}_s{seed}.parquet`" in md
    assert r"peak_car\d+_(front\|rear)_Pa" in md  # a pattern's bar does not split the Markdown table
