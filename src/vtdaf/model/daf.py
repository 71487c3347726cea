"""The dynamic amplification factor of paper Eq. 11 under every fastener and bogie: σ_d / σ_0, the stress peak
of a run over the reference's (:mod:`vtdaf.model.scenario` makes both), for one car and for a train, and the
passage statistic of a train.  Tables in, tables out: the columns carry the units of ``*_UNITS``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vtdaf.model.prepared import scenario_keys

__all__ = ["daf_frame", "train_daf_frame", "passage_frame"]


def daf_frame(fasteners, fastener_x, sd_front, sd_rear, s0_front, s0_rear, v_kmh: float, lam: float,
              seed: int, sigma0: str = "per_fastener") -> pd.DataFrame:
    """Eq. 11 at the fasteners ``fasteners``: sigma_d / sigma_0 under the front and the rear bogie.

    ``fastener_x`` and the stress arrays [Pa] are indexed by fastener number.  ``sigma0`` is
    ``daf.sigma0``: the reference under the same fastener and bogie, or (``line``) its mean over the
    fasteners and both bogies of the sample.
    """
    idx = np.asarray(fasteners, dtype=np.int64)
    x = np.asarray(fastener_x)[idx]
    line = 0.5 * (np.mean(np.asarray(s0_front)[idx]) + np.mean(np.asarray(s0_rear)[idx]))
    rows = []
    for bogie, sd, s0 in (("front", sd_front, s0_front), ("rear", sd_rear, s0_rear)):
        sd, s0 = np.asarray(sd)[idx], np.asarray(s0)[idx]
        if sigma0 == "line":
            s0 = np.full_like(s0, line)
        rows.append(pd.DataFrame({"fastener": idx, "x_m": x, "bogie": bogie,
                                  "sigma_d_Pa": sd, "sigma_0_Pa": s0, "daf": sd / s0}))
    return _with_keys(pd.concat(rows, ignore_index=True), v_kmh, lam, seed)


def train_daf_frame(fasteners, fastener_x, sd_bogies, s0_bogies, v_kmh: float, lam: float, seed: int,
                    sigma0: str = "per_fastener") -> pd.DataFrame:
    """Eq. 11 under every bogie of a train: sigma_d / sigma_0 with both from the same bogie's time window
    (the rows of :attr:`vtdaf.model.kernels.layout.Outputs.peaks`: 2 c front, 2 c + 1 rear of car c).

    ``sd_bogies`` and ``s0_bogies`` (2 n_cars, n_f) [Pa] are the run's and the quasi-static passage's
    peaks; ``sigma0 = line`` takes the mean of ``s0_bogies`` over the fasteners and every bogie.  Rows
    carry ``car`` (1 leads) beside ``bogie``.
    """
    sd_bogies, s0_bogies = np.asarray(sd_bogies), np.asarray(s0_bogies)
    frames = []
    for c in range(sd_bogies.shape[0] // 2):
        df = daf_frame(fasteners, fastener_x, sd_bogies[2 * c], sd_bogies[2 * c + 1], s0_bogies[2 * c],
                       s0_bogies[2 * c + 1], v_kmh, lam, seed, sigma0="per_fastener")
        df.insert(df.columns.get_loc("bogie"), "car", np.int64(c + 1))
        frames.append(df)
    out = pd.concat(frames, ignore_index=True)
    if sigma0 == "line":
        out["sigma_0_Pa"] = float(np.mean(out["sigma_0_Pa"]))
        out["daf"] = out["sigma_d_Pa"] / out["sigma_0_Pa"]
    return out


def passage_frame(fasteners, fastener_x, sd_bogies, s0_bogies, v_kmh: float, lam: float, seed: int) -> pd.DataFrame:
    """The passage statistic under each fastener: the largest dynamic stress of the whole train over its
    largest quasi-static one, max_b sigma_d / max_b sigma_0 over every bogie b (for one car, over its two),
    units :data:`vtdaf.tables.PASSAGE`; ``car_of_max`` (1 leads) and ``bogie_of_max`` say which bogie gave sigma_d."""
    idx = np.asarray(fasteners, dtype=np.int64)
    sd, s0 = np.asarray(sd_bogies)[:, idx], np.asarray(s0_bogies)[:, idx]
    b = np.argmax(sd, axis=0)
    sd_max, s0_max = sd.max(axis=0), s0.max(axis=0)
    df = pd.DataFrame({"fastener": idx, "x_m": np.asarray(fastener_x)[idx], "sigma_d_max_Pa": sd_max,
                       "sigma_0_max_Pa": s0_max, "passage_daf": sd_max / s0_max, "car_of_max": b // 2 + 1,
                       "bogie_of_max": np.where(b % 2 == 0, "front", "rear")})
    return _with_keys(df, v_kmh, lam, seed)


def _with_keys(df: pd.DataFrame, v_kmh: float, lam: float, seed: int) -> pd.DataFrame:
    keys = pd.DataFrame(scenario_keys(len(df), v_kmh, lam, seed))
    return pd.concat([keys, df.reset_index(drop=True)], axis=1)


