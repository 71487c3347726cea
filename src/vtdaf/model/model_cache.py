"""A prepared model and its sigma_0 reference kept on disk between commands, keyed by the config and the code.

Why.  ``vtdaf scenario`` pays, before its first step, for the model build (FE modes, coupling integrals,
matrices), the stable-step check (Lanczos on the coupled system) and the exact quasi-static reference of
paper Eq. 11 under every fastener: on the paper's track about a second of the command's start, the same for
every scenario of one config.  The workflow's model stage saves the same parts once for all its dynamics
jobs (``results/model/prepared.npz`` and the reference table); this cache does it for the command line.

What is kept.  Per key, two files in :func:`cache_dir`: ``prepared-<key>.npz`` (:func:`vtdaf.model.prepared.save`:
the kernel's track arrays, the stable step, the static start) and ``sigma0-<key>.npz`` (the reference
passage's peaks per bogie, ``bogie_peaks_Pa`` (2 n_cars, n_f) [Pa]).  The key is the SHA-256 of the
config's hash and of the bytes of every source file of :mod:`vtdaf.model` (the package that builds both), so
that an edit of the code or another config never reads a stale entry.  Both files are written atomically
(:func:`vtdaf.model.prepared.save_arrays`, readable as the umask says); an entry that cannot be read is rebuilt.

A run from a cached entry is the run from a built model bit for bit (:func:`vtdaf.model.prepared.run` is
:func:`vtdaf.model.simulate.run_dynamic`'s explicit run; ``tests/test_model_cache.py`` compares them).
"""

from __future__ import annotations

import hashlib
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vtdaf.model import prepared as prep_mod
from vtdaf.model.params import ModelConfig

#: Environment variable naming the cache folder (default: ``$XDG_CACHE_HOME/vtdaf``, else ``~/.cache/vtdaf``).
CACHE_ENV = "VTDAF_CACHE_DIR"


def cache_dir() -> Path:
    """The folder of the cache: ``$VTDAF_CACHE_DIR``, else ``$XDG_CACHE_HOME/vtdaf``, else ``~/.cache/vtdaf``."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "vtdaf"


def _code_digest() -> str:
    """SHA-256 of the source files of vtdaf.model (its kernels included), in name order."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def cache_key(cfg: ModelConfig) -> str:
    """The entry's key (16 hex digits): the config's hash with the digest of the model's code."""
    return hashlib.sha256(f"{cfg.config_hash()}:{_code_digest()}".encode()).hexdigest()[:16]


@dataclass
class CachedModel:
    """A prepared model (:class:`vtdaf.model.prepared.Prepared`, with its stable step and static start), its
    sigma_0 reference per bogie [Pa] (None when ``daf.reference`` is not the quasi-static solve), and where
    they came from: ``hit`` True when both were read from the cache."""

    prepared: prep_mod.Prepared
    sigma0_bogie_peaks_Pa: np.ndarray | None
    hit: bool
    key: str


def _paths(key: str, folder: Path) -> tuple[Path, Path]:
    return folder / f"prepared-{key}.npz", folder / f"sigma0-{key}.npz"


def _read(cfg: ModelConfig, key: str, folder: Path, with_reference: bool):
    """The entry, or None when it is missing or unreadable (then it is rebuilt)."""
    p_path, r_path = _paths(key, folder)
    if not p_path.exists() or (with_reference and not r_path.exists()):
        return None
    try:
        prep = prep_mod.load(p_path, cfg)
        ref = None
        if with_reference:
            with np.load(r_path, allow_pickle=False) as z:
                ref = np.array(z["bogie_peaks_Pa"])
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, prep_mod.SimulationError):
        return None
    return prep, ref


def cached_model(cfg: ModelConfig, *, folder: Path | None = None, log=None) -> CachedModel:
    """The prepared model and sigma_0 reference of ``cfg``: read from ``folder`` (default :func:`cache_dir`)
    when an entry of this key is there, else built (:func:`vtdaf.model.simulate.build_model`, its
    :meth:`~vtdaf.model.simulate.Model.prepared` and :func:`vtdaf.model.scenario.reference`) and saved.
    ``log`` (a text stream) gets one line saying which."""
    folder = cache_dir() if folder is None else Path(folder)
    key = cache_key(cfg)
    with_reference = cfg.daf.reference == "quasi_static"
    entry = _read(cfg, key, folder, with_reference)
    if entry is not None:
        if log is not None:
            print(f"vtdaf: prepared model {key} read from {folder}", file=log)
        return CachedModel(entry[0], entry[1], True, key)
    from vtdaf.model.scenario import reference
    from vtdaf.model.simulate import build_model

    model = build_model(cfg)
    prep = model.prepared(full=True)
    ref = reference(model).bogie_peaks_Pa if with_reference else None
    p_path, r_path = _paths(key, folder)
    prep_mod.save(prep, p_path)
    if with_reference:
        prep_mod.save_arrays(r_path, {"bogie_peaks_Pa": ref})
    if log is not None:
        print(f"vtdaf: prepared model {key} built and saved in {folder}", file=log)
    return CachedModel(prep, ref, False, key)
