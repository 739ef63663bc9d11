# Open loop: the 1200 mm Origa P210 stage of seed 002 (46 kg payload, 3.5 kgf static friction)
# on its current-commanded valve: 550 mA (closed zone) -> 350 mA (linear zone, direction A) at
# 0.2 s, with the valve's 50 Hz dither. Ground-truth metrics.
plcrt: 1
name: origa_current_step
doc: Current step 550 mA -> 350 mA on the emulated Origa P210 1200 mm stage.
period: 1 ms
duration: 3 s

blocks:
  cmd: {type: signal.step, time: 200 ms, initial: 0.55, final: 0.35}

io:
  stage:
    type: emulator.cylinder
    preset: origa_p210_1200
    valve: current5
    initial_position: 0.1
    in: {valve_cmd: cmd.y}

metrics:
  max_speed: {max_abs: stage.true_velocity}
  p_min: {min: stage.true_p_min}
  p_max: {max: stage.true_p_max}
  final_position: {final: stage.true_position}
