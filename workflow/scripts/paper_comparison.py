"""Stage 9: every number the paper prints beside this run's value (Parquet and CSV)."""
import sys

from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.stats import comparison, fidelity
from vtdaf.config import reading_summary

inp = snakemake.input
df, units = comparison.paper_comparison(
    io.read_table(inp.regression, tables.REGRESSION), io.read_table(inp.residuals, tables.TABLE8_RESIDUALS),
    io.read_table(inp.predictions, tables.TABLE9_PREDICTIONS),
    io.read_table(inp.conditional, tables.FIG13_CONDITIONAL), io.read_table(inp.fits, tables.FITS),
    extra_rows=[*io.read_table(inp.influence, tables.INFLUENCE_LENGTH).to_dict("records"),
                *comparison.table7_comparison_rows(io.read_table(inp.table7, tables.TABLE7_MANAGEMENT)),
                *fidelity.comparison_rows(io.read_table(inp.surface_cells, tables.SURFACE_CELLS),
                                          io.read_table(inp.surface_summary, tables.SURFACE_SUMMARY))])
reading = reading_summary(cfg)
print(f"reading of the paper in use: {reading}", file=sys.stderr)
io.write_table(df, snakemake.output.table, tables.PAPER_COMPARISON, config=cfg,
               extra={"reading": reading})
io.write_csv(df, snakemake.output.csv)
