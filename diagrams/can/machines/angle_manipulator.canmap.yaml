# The angle manipulator's bus: a CiA 401 I/O module (two MPYE valves 0..10 V, four chamber
# pressures), a CiA 406 rotary encoder at the emulator's 40,000 counts per revolution (scale
# 2 pi / 40000 rad), and the ground truth on an instrumentation node.
nodes:
  io:  {id: 1, eds: ../../../io/eds/plcrt_io401.eds}
  enc: {id: 11, eds: ../../../io/eds/plcrt_enc406.eds}
  lab: {id: 21, eds: ../../../io/eds/plcrt_lab.eds}
channels:
  valve_cmd:  {to: [io.ao1, io.ao2], unit: V, scale: 0.000305185 V, safe: 5 V}
  pressure:   {from: [io.ai1, io.ai2, io.ai3, io.ai4], unit: Pa, scale: 30.5185 Pa}
  angle:      {from: [enc.position], unit: rad, scale: 0.00015707963267948966 rad}
  true_angle: {from: [lab.2000.1], unit: rad}
  true_rate:  {from: [lab.2000.2], unit: rad/s}
