"""The on-disk cache of prepared models (vtdaf.model.model_cache) against the model built afresh: the same
scenario bit for bit, a hit the second time, a new entry for another config, a broken entry rebuilt, and
``vtdaf scenario`` printing the same summary with and without the cache.

Short track: 9 slabs (51.03 m, 81 fasteners), a 24 m run at 300 km/h."""

import json
import os
import stat
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from vtdaf.model import model_cache as mc
from vtdaf.model.params import from_dict
from vtdaf.model.scenario import Reference
from vtdaf.model.simulate import build_model
from vtdaf.stats.scenario_fit import run_scenario

SHORT = {"track": {"n_slabs": 9}, "solver": {"start_offset_m": 22.0, "run_length_m": 24.0}}


@pytest.fixture(scope="module")
def cfg():
    return from_dict(SHORT)


def _cached_result(entry, v, lam, seed):
    ref = Reference("quasi_static", entry.sigma0_bogie_peaks_Pa, 0.0, False)
    return run_scenario(entry.prepared, v, lam, seed, ref=ref)


def test_cached_scenario_is_the_built_models_bit_for_bit(cfg, tmp_path):
    """A miss builds and saves the entry, a hit reads it; the scenario on either is the scenario on the model
    built afresh: every peak, the reference, the DAF table and the fit the same bits."""
    built = run_scenario(build_model(cfg), 300.0, 0.632, 1)
    miss = mc.cached_model(cfg, folder=tmp_path)
    hit = mc.cached_model(cfg, folder=tmp_path)
    assert not miss.hit and hit.hit and miss.key == hit.key
    for entry in (miss, hit):
        res = _cached_result(entry, 300.0, 0.632, 1)
        assert np.array_equal(res.run.bogie_peaks_Pa, built.run.bogie_peaks_Pa)
        assert np.array_equal(res.run.history, built.run.history)
        assert np.array_equal(entry.sigma0_bogie_peaks_Pa, built.reference.bogie_peaks_Pa)
        pd.testing.assert_frame_equal(res.daf, built.daf, check_exact=True)
        assert (res.fit.mu, res.fit.beta) == (built.fit.mu, built.fit.beta)
        got, want = res.summary(), built.summary()
        got.pop("wall_s"), want.pop("wall_s")
        assert got == want
        for (t1, d1), (t2, d2) in zip(res.tables(entry.prepared), built.tables(build_model(cfg)), strict=True):
            assert t1 is t2
            pd.testing.assert_frame_equal(d1, d2, check_exact=True)


def test_key_follows_the_config_and_the_code(cfg, tmp_path, monkeypatch):
    """Another config is another entry; so is an edit of the model's code (the digest of its files)."""
    other = from_dict({**SHORT, "subgrade": {"stiffness_N_m2": 1.5e8}})
    assert mc.cache_key(other) != mc.cache_key(cfg)
    key = mc.cache_key(cfg)
    monkeypatch.setattr(mc, "_code_digest", lambda: "edited")
    assert mc.cache_key(cfg) != key


def test_broken_entry_is_rebuilt_and_files_follow_the_umask(cfg, tmp_path):
    """A truncated file is not read: the entry is built again and written whole; the files get the mode a new
    file gets under the umask (here 022: rw-r--r--)."""
    old = os.umask(0o022)
    try:
        first = mc.cached_model(cfg, folder=tmp_path)
        p_path, _ = mc._paths(first.key, tmp_path)
        p_path.write_bytes(p_path.read_bytes()[:100])
        again = mc.cached_model(cfg, folder=tmp_path)
    finally:
        os.umask(old)
    assert not again.hit
    assert mc.cached_model(cfg, folder=tmp_path).hit
    for f in tmp_path.iterdir():
        assert stat.S_IMODE(f.stat().st_mode) == 0o644, f
    assert not [f for f in tmp_path.iterdir() if f.name.startswith(".")]  # no temporary file left


def test_cache_folder_from_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv(mc.CACHE_ENV, str(tmp_path / "c"))
    assert mc.cache_dir() == tmp_path / "c"
    monkeypatch.delenv(mc.CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert mc.cache_dir() == tmp_path / "xdg" / "vtdaf"


def test_scenario_command_same_summary_with_and_without_the_cache(tmp_path):
    """``vtdaf scenario`` on the short track: a miss, a hit and ``--no-cache`` print the same summary (all but
    the run's wall time), and the log says where the model came from."""
    cfg_path = tmp_path / "short.yaml"
    cfg_path.write_text("track:\n  n_slabs: 9\nsolver:\n  start_offset_m: 22.0\n  run_length_m: 24.0\n")
    env = {**os.environ, mc.CACHE_ENV: str(tmp_path / "cache")}
    out = []
    for extra in ([], [], ["--no-cache"]):
        p = subprocess.run([sys.executable, "-m", "vtdaf", "scenario", "--speed", "300", "--lam", "0.632",
                            "--config", str(cfg_path), "--json", *extra], capture_output=True, text=True, env=env,
                           check=True)
        out.append((json.loads(p.stdout), p.stderr))
    assert "built and saved" in out[0][1] and "read from" in out[1][1] and "prepared model" not in out[2][1]
    summaries = [s for s, _ in out]
    for s in summaries:
        s.pop("wall_s")
    assert summaries[0] == summaries[1] == summaries[2]
    assert summaries[0]["n"] > 0 and summaries[0]["reference"] == "quasi_static"
