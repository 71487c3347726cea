"""vtdaf.io: files the project writes get the mode the umask gives, land atomically, and keep their bytes."""

import os
import stat
import subprocess
import sys

import pandas as pd
import pytest

from vtdaf import io
from vtdaf.tables import Table

FRAME = pd.DataFrame({"v_kmh": [400.0, 350.0], "daf": [1.2, 1.1]})
UNITS = {"v_kmh": "km/h", "daf": "-"}
TEST = Table("test", "A table for the tests.", UNITS)

# Written in a child process so that the test's umask does not leak into the rest of the session.
WRITE = """
import os, sys
import pandas as pd
from vtdaf import io
from vtdaf.tables import Table
os.umask(int(sys.argv[1], 8))
df = pd.DataFrame({"v_kmh": [400.0, 350.0], "daf": [1.2, 1.1]})
io.write_table(df, sys.argv[2] + "/t.parquet", Table("test", "-", {"v_kmh": "km/h", "daf": "-"}))
io.write_csv(df, sys.argv[2] + "/t.csv")
"""


@pytest.mark.parametrize("umask, mode", [("022", 0o644), ("077", 0o600), ("002", 0o664)])
def test_written_files_have_the_umask_mode(tmp_path, umask, mode):
    r = subprocess.run([sys.executable, "-c", WRITE, umask, str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for name in ("t.parquet", "t.csv"):
        assert stat.S_IMODE(os.stat(tmp_path / name).st_mode) == mode, (name, umask)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "t.parquet"]  # no temporary left


def test_same_table_same_bytes_and_readable(tmp_path):
    a = io.write_table(FRAME, tmp_path / "a.parquet", TEST, config_hash="x")
    b = io.write_table(FRAME, tmp_path / "b.parquet", TEST, config_hash="x")
    assert a.read_bytes() == b.read_bytes()
    pd.testing.assert_frame_equal(io.read_table(a, TEST), FRAME)
    assert io.read_units(a) == UNITS
    assert (tmp_path / "c.csv").exists() is False
    io.write_csv(FRAME, tmp_path / "c.csv")
    assert (tmp_path / "c.csv").read_text() == "v_kmh,daf\n400.0,1.2\n350.0,1.1\n"


def test_failed_write_leaves_nothing(tmp_path):
    def fail(tmp):
        open(tmp, "w").write("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        io.atomic_write(tmp_path / "x.parquet", fail)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(io.TableError, match="column.s. daf are not declared"):
        io.write_table(FRAME, tmp_path / "y.parquet", Table("test", "-", {"v_kmh": "km/h"}))
    assert list(tmp_path.iterdir()) == []
