# Seed 003's platform: four proportional pressure regulators on CiA 401 analogue outputs
# (0..10 bar), the pose sensors (two inclinometers at the emulator's 1e-4 rad, the height
# transducer at 1e-5 m around 0.5 m) on analogue inputs, the ground truth on an
# instrumentation node.
nodes:
  io:  {id: 1, eds: ../../../io/eds/plcrt_io401.eds}
  lab: {id: 21, eds: ../../../io/eds/plcrt_lab.eds}
channels:
  pressure_cmd: {to: [io.ao1, io.ao2, io.ao3, io.ao4], unit: Pa, scale: 30.5185 Pa, safe: 0 Pa}
  pose:         {from: [io.ai1, io.ai2, io.ai3], scale: [0.0001, 0.0001, 0.00001], offset: [0, 0, 0.5]}
  true_pose:    {from: [lab.2000.1, lab.2000.2, lab.2000.3]}
