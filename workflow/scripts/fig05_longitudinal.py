"""Fig. 5: subgrade stress at the monitored fastener against the car's relative position, simulated and
quasi-static (the model's influence-line counterpart of paper Eq. 9)."""
from vtdaf import workflow_support as ws

cfg = ws.start_script(snakemake)
from vtdaf import figures, io
from vtdaf.model.analytical import laminated_beam_stress
from vtdaf.model.simulate import build_model, static_passage_kPa
from vtdaf.model.track import laminated_track_properties

history = io.read_table(snakemake.input.history, kind="history")
peaks = io.read_table(snakemake.input.peaks, kind="peaks")
fastener = ws.monitored_fasteners(history)[0]
x_f = float(peaks.loc[peaks["fastener"] == fastener, "x_m"].iloc[0])
x_car = history["x_car_m"].to_numpy()
model = build_model(cfg)
static = static_passage_kPa(model, fastener, x_car)
# Eq. 9 for the whole track: each axle load (two wheels) at its position relative to the fastener.
axle_x = x_car[:, None] + model.car.wheel_offsets[None, :] - x_f
eq9 = sum(laminated_beam_stress(axle_x[:, j], [2 * model.car.static_wheel_load], [0.0],
                                **laminated_track_properties(cfg)) for j in range(4)) / 1e3
v = float(history["v_kmh"].iloc[0])
figures.fig5_longitudinal(x_car - x_f, history[f"f{fastener}_subgrade_stress_Pa"].to_numpy() / 1e3, static,
                          ws.figure_paths(snakemake), label_sim=f"simulated, {v:g} km/h", eq9_kPa=eq9)
