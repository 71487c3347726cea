"""Site 4: each (stretch, realisation, speed) of a record: the DAF sample's design value at p beside the
predictor φ(v, λ, p) of Eq. 25 at the stretch's whole-band λ and at λ for the DAF, each with the ends of its
interval (vtdaf.inspection.site.comparison); and the spread over the realisations (vtdaf.inspection.site.spread)."""
from vtdaf import workflow_support as ws
from vtdaf import config as vc
cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.inspection import design, site

choice = snakemake.params.coefficients
files = list(snakemake.input.coefficients)
if choice == "paper":
    coef = design.load_coefficients("paper")
elif choice == "fitted":
    coef = design.load_coefficients(None, fitted=files[0])
else:
    coef = design.load_coefficients(files[0])
table, units = site.comparison(io.read_table(snakemake.input.stretches, tables.SITE_STRETCHES),
                               io.read_table(snakemake.input.fits, tables.SITE_FITS), snakemake.params.p, coef,
                               effective=io.read_table(snakemake.input.effective, tables.SITE_EFFECTIVE))
spread, spread_units = site.spread(table)
# the coefficients named as configured, not by the resolved path
extra = {"site": {"record": snakemake.wildcards.record, "p": float(snakemake.params.p), "coefficients": choice,
                  "coefficients_source": coef.source if choice in vc.SITE_COEFFICIENTS else choice}}
io.write_table(table, snakemake.output.table, tables.SITE_SUMMARY, config=cfg, extra=extra)
io.write_csv(table, snakemake.output.csv)
io.write_table(spread, snakemake.output.spread, tables.SITE_SPREAD, config=cfg, extra=extra)
io.write_csv(spread, snakemake.output.spread_csv)
