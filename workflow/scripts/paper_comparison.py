"""Stage 9: every number the paper prints beside this run's value (Parquet and CSV)."""
import sys

from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io
from vtdaf.stats import comparison, fidelity
from vtdaf.model.params import reading_summary

inp = snakemake.input
df, units = comparison.paper_comparison(
    io.read_table(inp.regression, kind="regression"), io.read_table(inp.residuals, kind="table8_residuals"),
    io.read_table(inp.predictions, kind="table9_predictions"),
    io.read_table(inp.conditional, kind="fig13_conditional"), io.read_table(inp.fits, kind="fits"),
    extra_rows=[*io.read_table(inp.influence, kind="influence_length").to_dict("records"),
                *comparison.table7_comparison_rows(io.read_table(inp.table7, kind="table7_management")),
                *fidelity.comparison_rows(io.read_table(inp.surface_cells, kind="surface_cells"),
                                          io.read_table(inp.surface_summary, kind="surface_summary"))])
reading = reading_summary(cfg)
print(f"reading of the paper in use: {reading}", file=sys.stderr)
io.write_table(df, snakemake.output.table, kind="paper_comparison", units=units, config=cfg,
               extra={"reading": reading})
io.write_csv(df, snakemake.output.csv)
