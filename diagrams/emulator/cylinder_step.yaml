# Open loop: one Festo DGC-25-500 (seed 000) driven by an MPYE valve step 5 V -> 8 V at 0.1 s.
# The slider starts at mid-stroke with both chambers at the centre equilibrium pressure and runs
# into the +x end cap (cushioned). Metrics are computed on ground truth (true_* channels):
#   max_speed [m/s]: largest |slider velocity|; p_min / p_max [Pa, absolute]: lowest / highest
#   pressure in either chamber over the run.
plcrt: 1
name: cylinder_step
doc: MPYE step 5 V -> 8 V on one emulated DGC-25-500; open-loop speed and chamber pressures.
period: 1 ms
duration: 1.5 s

blocks:
  cmd: {type: signal.step, time: 100 ms, initial: 5, final: 8}

io:
  cyl:
    type: emulator.cylinder
    preset: dgc25_500
    valve: mpye
    supply_pressure_gauge: 6 bar   # 701325 Pa absolute
    temperature: 20 degC
    initial_position: 0.5
    substeps: 10
    seed: 1
    in: {valve_cmd: cmd.y}

metrics:
  max_speed: {max_abs: cyl.true_velocity}
  p_min: {min: cyl.true_p_min}
  p_max: {max: cyl.true_p_max}
  final_position: {final: cyl.true_position}
