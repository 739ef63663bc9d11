# Seed 002's rod-less stage: its current valve (0..0.8 A) on a CiA 401 analogue output (2^-15 A
# per count), the chamber pressures (absolute) on two analogue inputs, the 20 um rotary encoder
# as a CiA 406 encoder reporting micrometres, the ground truth on an instrumentation node.
nodes:
  io:  {id: 1, eds: ../../../io/eds/plcrt_io401.eds}
  enc: {id: 11, eds: ../../../io/eds/plcrt_enc406.eds}
  lab: {id: 21, eds: ../../../io/eds/plcrt_lab.eds}
channels:
  valve_cmd:     {to: [io.ao1], unit: A, scale: 0.000030517578125 A, safe: 0.55 A}
  p_a:           {from: [io.ai1], unit: Pa, scale: 30.5185 Pa}
  p_b:           {from: [io.ai2], unit: Pa, scale: 30.5185 Pa}
  position:      {from: [enc.position], unit: m}
  true_position: {from: [lab.2000.1], unit: m}
