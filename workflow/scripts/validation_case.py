"""Validation 1: one vehicle as one train length at one speed over every (λ, seed) of config `validation`:
the per-fastener largest values of each run and their statistics (vtdaf.stats.field_validation)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
import sys
import time

from vtdaf import io, tables
from vtdaf.model.simulate import build_model
from vtdaf.stats import field_validation as fv

t0 = time.perf_counter()
wc, val = snakemake.wildcards, snakemake.params.validation
case = fv.case_config(cfg, wc.vehicle, int(wc.cars))
model = build_model(case)
samples = fv.samples(val["lams"], val["seeds"])
instrument = fv.Instrument(float(val["instrument"]["lowpass_Hz"]), int(val["instrument"]["order"]))
peaks, stats = fv.run_case(model, wc.vehicle, float(wc.v), samples, instrument, n_sample=int(val["sample_fasteners"]),
                           log=sys.stderr)
extra = {"validation": {"vehicle": wc.vehicle, "cars": int(wc.cars), "instrument": instrument.name,
                        "track_n_slabs": case.track.n_slabs, "start_offset_m": case.solver.start_offset_m}}
io.write_table(peaks, snakemake.output.peaks, tables.VALIDATION_PEAKS, config=case,
               scenario=ws.scenario_meta(float(wc.v)), extra=extra)
io.write_table(stats, snakemake.output.stats, tables.VALIDATION_CASE, config=case,
               scenario=ws.scenario_meta(float(wc.v)), extra=extra)
print(f"{wc.vehicle} x{wc.cars} v={wc.v} km/h: {len(samples)} runs in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
