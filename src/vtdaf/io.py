"""Reading and writing vtdaf's Parquet tables.

Every table carries one file-metadata key, ``vtdaf``, holding JSON (schema version, package version, the
resolved model config, its hash, the table kind and the scenario), and a unit in the metadata of every column
(``{"unit": "Pa"}``), so that a table alone says how it was made.  No timestamps and no git revision are
written (those go into the workflow's run manifest), so the same inputs give the same bytes.  Files are
written to a temporary name and renamed (:func:`atomic_write`), so a failed run leaves no partial file
behind, and they get the mode the umask gives, as any other program's files (0644 under umask 022).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from vtdaf import __version__
from vtdaf.tables import TABLES, Table, of_kind

if TYPE_CHECKING:  # pandas is imported where a table is read or written as a DataFrame, not by the lean jobs
    import pandas as pd

SCHEMA_VERSION = 1
META_KEY = b"vtdaf"


class TableError(ValueError):
    """A table that does not have the columns, units or metadata vtdaf expects."""


def _umask() -> int:
    """The process's umask (read by setting it and putting it back: there is no call that only reads it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: str | Path, write) -> Path:
    """Write a file through ``write(tmp_path)`` to a temporary name beside ``path``, then rename it into place.

    The temporary file is made private (``mkstemp``: mode 0600) so that nobody reads it half-written; before
    the rename it gets the mode a newly created file gets under the umask (0666 & ~umask), so the result is
    readable by whoever the umask allows (colleagues on a shared disk, the cluster's nodes).  On any error
    the temporary file is removed and nothing is left at ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_table(df: pd.DataFrame, path: str | Path, table: Table, *, config=None, config_hash: str = "",
                scenario: dict | None = None, extra: dict | None = None) -> Path:
    """Write ``df`` to ``path`` atomically as a ``table`` (:mod:`vtdaf.tables`), with file metadata and the
    declared unit of every column (a column the table does not declare raises :class:`TableError`).

    ``config`` (a :class:`vtdaf.model.params.ModelConfig`) puts the resolved model values (``config``) and their
    hash (``config_hash``) into the metadata; without it only ``config_hash`` is written, if given.
    """
    if config is not None:
        config_hash = config.config_hash()
    units = _units(table, df.columns)
    return _write_arrow(pa.Table.from_pandas(df, preserve_index=False), path, kind=table.kind, units=units,
                        config_hash=config_hash, config=config, scenario=scenario, extra=extra)


def _units(table: Table, names) -> dict[str, str]:
    try:
        return table.units_for(names)
    except KeyError as exc:
        raise TableError(exc.args[0]) from None


def write_columns(columns: dict, path: str | Path, table: Table, *, config=None, config_hash: str = "",
                  scenario: dict | None = None, extra: dict | None = None) -> Path:
    """:func:`write_table` for a table given as ``{name: numpy array}`` (in column order), without pandas: the
    same bytes as ``write_table(pd.DataFrame(columns), ...)``, for the jobs that do not import pandas."""
    if config is not None:
        config_hash = config.config_hash()
    units = _units(table, columns)
    arrow = pa.Table.from_arrays([_arrow_array(np.asarray(a)) for a in columns.values()], names=list(columns))
    return _write_arrow(arrow, path, kind=table.kind, units=units, config_hash=config_hash, config=config,
                        scenario=scenario, extra=extra)


# pyarrow's own numpy conversions (pa.array, Array.to_numpy) import pandas to check for its types; the lean
# jobs wrap and unwrap the buffers of plain numeric and boolean columns (no nulls) themselves.

def _arrow_array(a: np.ndarray) -> pa.Array:
    """A 1-d numeric, boolean or string numpy array as an Arrow array of the same values (no nulls)."""
    a = np.ascontiguousarray(a)
    if a.ndim == 1 and (a.dtype.kind == "U" or (a.dtype.kind == "O" and all(isinstance(x, str) for x in a))):
        data = [str(x).encode() for x in a]
        # large_string, the type pandas' string columns are written as, so that both writers agree
        offsets = np.zeros(a.size + 1, dtype=np.int64)
        np.cumsum([len(d) for d in data], out=offsets[1:])
        return pa.Array.from_buffers(pa.large_string(), a.size,
                                     [None, pa.py_buffer(offsets), pa.py_buffer(b"".join(data))])
    if a.ndim != 1 or a.dtype.kind not in "biuf":
        raise TableError(f"write_columns takes 1-d numeric, boolean or string columns, got {a.dtype} of shape "
                         f"{a.shape}")
    if a.dtype == np.bool_:
        return pa.Array.from_buffers(pa.bool_(), a.size, [None, pa.py_buffer(np.packbits(a, bitorder="little"))])
    return pa.Array.from_buffers(pa.from_numpy_dtype(a.dtype), a.size, [None, pa.py_buffer(a)])


def _numpy_column(column: pa.ChunkedArray, name: str, path) -> np.ndarray:
    """A numeric or boolean Arrow column without nulls as a new (writable) numpy array."""
    t = column.type
    if not (pa.types.is_integer(t) or pa.types.is_floating(t) or pa.types.is_boolean(t)) or column.null_count:
        raise TableError(f"{path}: column {name!r} is {t} with {column.null_count} nulls; read_columns "
                         f"reads numeric and boolean columns without nulls")
    if pa.types.is_boolean(t):
        dtype = np.dtype(bool)
        parts = [np.unpackbits(np.frombuffer(ch.buffers()[1], dtype=np.uint8), count=ch.offset + len(ch),
                               bitorder="little")[ch.offset:].astype(bool) for ch in column.chunks]
    else:
        dtype = np.dtype(t.to_pandas_dtype())
        parts = [np.frombuffer(ch.buffers()[1], dtype=dtype, count=len(ch), offset=ch.offset * dtype.itemsize)
                 for ch in column.chunks]
    return np.concatenate(parts) if parts else np.empty(0, dtype)


def _write_arrow(table: pa.Table, path, *, kind, units, config_hash, config, scenario, extra) -> Path:
    """The tail of :func:`write_table` and :func:`write_columns`: units, metadata, atomic zstd Parquet."""
    fields = [f.with_metadata({"unit": units[f.name]}) for f in table.schema]
    meta = {"schema_version": SCHEMA_VERSION, "package_version": __version__, "kind": kind,
            "config_hash": config_hash, "scenario": scenario or {}}
    if config is not None:
        meta["config"] = config.to_dict()
    if extra:
        meta.update(extra)
    schema = pa.schema(fields, metadata={META_KEY: json.dumps(meta, sort_keys=True).encode()})
    table = table.cast(schema)
    return atomic_write(path, lambda tmp: pq.write_table(table, tmp, compression="zstd", write_statistics=False))


def write_csv(df: pd.DataFrame, path: str | Path) -> Path:
    """Write a table as CSV atomically (a human-readable twin of a Parquet table), "\n" line ends."""
    return atomic_write(path, lambda tmp: df.to_csv(tmp, index=False, lineterminator="\n"))


def read_metadata(path: str | Path) -> dict:
    """The ``vtdaf`` metadata of a table (raises :class:`TableError` if absent)."""
    schema = pq.read_schema(path)
    raw = (schema.metadata or {}).get(META_KEY)
    if raw is None:
        raise TableError(f"{path}: not a vtdaf table (no 'vtdaf' metadata key)")
    return json.loads(raw)


def column_names(path: str | Path) -> list[str]:
    """A table's column names in order, from its schema (no column is read)."""
    return pq.read_schema(path).names


def read_units(path: str | Path) -> dict[str, str]:
    schema = pq.read_schema(path)
    return {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in schema}


def read_table(path: str | Path, table: Table | str | None = None) -> pd.DataFrame:
    """Read a vtdaf table; with ``table`` (a :mod:`vtdaf.tables` declaration, or its kind's name), check that
    the file is of its kind."""
    import pandas as pd

    _check_kind(path, table)
    return pd.read_parquet(path)


def read_columns(path: str | Path, columns: list[str], table: Table | str | None = None) -> list:
    """The named columns of a vtdaf table as (writable) numpy arrays, without pandas; with ``table``
    (:mod:`vtdaf.tables`), check that the file is of its kind."""
    _check_kind(path, table)
    with pq.ParquetFile(path) as f:
        table = f.read(columns=columns, use_pandas_metadata=False)
    # copies, not pyarrow's read-only views: numba would compile a kernel of its own for read-only arrays
    return [_numpy_column(table.column(c), c, path) for c in columns]


def _check_kind(path, table: Table | str | None) -> None:
    if isinstance(table, str):  # a user's kind name: the declared table of that kind
        try:
            table = of_kind(table)
        except KeyError as exc:
            raise TableError(exc.args[0]) from None
    meta = read_metadata(path)
    if table is not None and meta.get("kind") != table.kind:
        raise TableError(f"{path}: expected a {table.kind!r} table, found {meta.get('kind')!r}")


def describe_table(path: str | Path, n_rows: int = 5) -> str:
    """Human-readable summary: metadata, columns with units and dtypes, first rows (``vtdaf inspect``)."""
    import pandas as pd

    meta = read_metadata(path)
    units = read_units(path)
    df = pd.read_parquet(path)
    declared = TABLES.get(meta.get("kind"))
    lines = [f"{path}", f"  kind: {meta.get('kind')}   rows: {len(df)}   schema v{meta.get('schema_version')}"
             f"   vtdaf {meta.get('package_version')}   config {meta.get('config_hash')}"]
    if declared is not None:
        lines.append(f"  {declared.doc}")
        if declared.keys:
            lines.append(f"  keys: {', '.join(declared.keys)}")
    if meta.get("scenario"):
        lines.append("  scenario: " + ", ".join(f"{k}={v}" for k, v in meta["scenario"].items()))
    for k, v in meta.items():
        if k not in ("kind", "schema_version", "package_version", "config_hash", "scenario", "config"):
            lines.append(f"  {k}: {json.dumps(v)}")
    if meta.get("config"):
        lines.append("  config (the model values the table was made with):")
        for sec, vals in meta["config"].items():
            lines.append(f"    {sec}: " + ", ".join(f"{k}={json.dumps(x)}" for k, x in vals.items()))
    lines.append("  columns:")
    for c in df.columns:
        undeclared = "" if declared is None or declared.unit_of(c) is not None else "   (not declared)"
        lines.append(f"    {c:<28} {str(df[c].dtype):<10} [{units.get(c, '')}]{undeclared}")
    with pd.option_context("display.width", 160, "display.max_columns", 12):
        lines.append(df.head(n_rows).to_string(index=False))
    return "\n".join(lines)
