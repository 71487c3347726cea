"""Fig. 5: subgrade stress at the monitored fastener against the car's relative position, simulated and
quasi-static (the model's influence-line counterpart of paper Eq. 9).

The tables are read as columns, without pandas, and the quasi-static curve takes the history's car positions
a block at a time (vtdaf.model.simulate.static_passage_kPa): 263 MB peak RSS on the paper's grid, 615 MB
when it read DataFrames and evaluated all 17600 positions at once."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import io, tables
from vtdaf.figures.reproduction import fig5_longitudinal
from vtdaf.model.analytical import laminated_beam_stress
from vtdaf.model.simulate import build_model, static_passage_kPa
from vtdaf.model.track import laminated_track_properties
from vtdaf.model import naming

fastener = naming.monitored_fasteners(io.column_names(snakemake.input.history))[0]
x_car, stress_Pa, v_kmh = io.read_columns(snakemake.input.history,
                                          ["x_car_m", f"f{fastener}_subgrade_stress_Pa", "v_kmh"], tables.HISTORY)
peak_fastener, peak_x = io.read_columns(snakemake.input.peaks, ["fastener", "x_m"], tables.PEAKS)
x_f = float(peak_x[peak_fastener == fastener][0])
model = build_model(cfg)
static = static_passage_kPa(model, fastener, x_car)
# Eq. 9 for the whole track: each axle load (two wheels) at its position relative to the fastener.
axle_x = x_car[:, None] + model.car.wheel_offsets[None, :] - x_f
eq9 = sum(laminated_beam_stress(axle_x[:, j], [2 * model.car.static_wheel_load], [0.0],
                                **laminated_track_properties(cfg)) for j in range(4)) / 1e3
v = float(v_kmh[0])
fig5_longitudinal(x_car - x_f, stress_Pa / 1e3, static, ws.figure_paths(snakemake),
                          label_sim=f"simulated, {v:g} km/h", eq9_kPa=eq9)
