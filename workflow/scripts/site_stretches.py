"""Site 1: a measured record read and checked, its stretches (as long as the model's track) with the λ of each
and λ for the DAF at every speed, and the profile under the model's track of every stretch, completed with the
short waves the record lacks where site.short_waves says so (vtdaf.inspection.site)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
import dataclasses
import sys

from vtdaf import io, tables
from vtdaf.inspection import site
from vtdaf.inspection.short_waves import ShortWaves

entry, record = snakemake.params.entry, snakemake.wildcards.record
spec = site.read_site_record(snakemake.input.record, site.RecordSettings.from_config(entry), cfg)
length, dx = cfg.track_length_m, cfg.irregularity.dx_m
window = snakemake.params.window_m
stretches = site.stretches(spec, spacing_m=snakemake.params.spacing_m, window_m=window, length_m=length, dx_m=dx)
short_waves = ShortWaves.from_config(snakemake.params.short_waves)
short_record = None
if short_waves is not None and snakemake.input.short_record:  # the record's own short waves: one realisation
    short_record = site.read_short_record(snakemake.input.short_record[0], entry["short_record"])
    short_waves = dataclasses.replace(short_waves, record=entry["short_record"]["path"], realisations=1,
                                      record_band_m=tuple(float(b) for b in entry["short_record"]["band_m"]))
profiles, runs = site.stretch_profiles(spec, stretches["from_m"], length_m=length, dx_m=dx, cfg=cfg,
                                       short_waves=short_waves, window_m=window, short_record=short_record)
level = "octave" if short_waves is None else short_waves.level
effective = site.effective_table(spec, stretches, cfg, snakemake.params.speeds_kmh, window_m=window, level=level)
rec = spec.record
# the path as configured (not as resolved), so that the same config gives the same bytes in any directory
extra = {"site": {"record": record, "record_path": entry["path"], "record_from_m": float(rec.x_m[0]),
                  "record_to_m": float(rec.x_m[-1]), "record_dx_m": rec.dx_m, "filtered": spec.filtered,
                  "recording_filter": spec.recording_filter, "band_m": list(spec.band_m), "notes": list(rec.notes),
                  "short_waves": snakemake.params.short_waves}}
io.write_columns(stretches, snakemake.output.stretches, tables.SITE_STRETCHES,
                 config=cfg, extra=extra)
io.write_columns(profiles, snakemake.output.profiles, tables.SITE_PROFILES,
                 config=cfg, extra=extra)
io.write_columns(runs, snakemake.output.realisations, tables.SITE_REALISATIONS,
                 config=cfg, extra=extra)
io.write_columns(effective, snakemake.output.effective, tables.SITE_EFFECTIVE,
                 config=cfg, extra=extra)
print(f"{record}: {rec.length_m:g} m every {rec.dx_m:g} m, band {spec.band_m[0]:g}-{spec.band_m[1]:g} m"
      f"{' (filtered)' if spec.filtered else ''}; {stretches['stretch'].size} stretches of {length:g} m, λ "
      + ", ".join(f"{x:.3f}" for x in stretches["lam"])
      + ("" if short_waves is None else f"; completed below {spec.band_m[0]:g} m, {short_waves.realisations} "
         f"realisation(s) each, level {short_waves.level}")
      + "".join(f"; {n}" for n in rec.notes), file=sys.stderr)
