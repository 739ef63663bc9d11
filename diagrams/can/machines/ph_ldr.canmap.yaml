# The PH-LDR's CAN buses: what a real rig of seed 000 would have in place of the NI c-RIO.
# field (the machine's bus, 1 Mbit/s):
#   io         CiA 401 I/O module: three analogue outputs to the MPYE valves (0..10 V), seven
#              analogue inputs (six SDE1 chamber pressures, the rig's temperature)
#   enc1..3    CiA 406 absolute linear encoders, 1 um steps (seed 000's encoders)
# lab (a second bus, as a lab's measuring system would be): the plant's ground truth for the
#   metrics, REAL32, from two instrumentation nodes (plcrt_lab.eds).
# Scaling: 16-bit analogue values with full scale 32767 (CiA 401 leaves the scaling to the
# device; these are common choices): 10 V -> 32767, 10 bar -> 32767, 0.01 K per count.
nodes:
  io:   {id: 1, eds: ../../../io/eds/plcrt_io401.eds}
  enc1: {id: 11, eds: ../../../io/eds/plcrt_enc406.eds}
  enc2: {id: 12, eds: ../../../io/eds/plcrt_enc406.eds}
  enc3: {id: 13, eds: ../../../io/eds/plcrt_enc406.eds}
  lab1: {id: 21, eds: ../../../io/eds/plcrt_lab.eds, bus: lab}
  lab2: {id: 22, eds: ../../../io/eds/plcrt_lab.eds, bus: lab}
channels:
  valve_cmd:   {to: [io.ao1, io.ao2, io.ao3], unit: V, scale: 0.000305185 V, safe: 5 V}
  q:           {from: [enc1.position, enc2.position, enc3.position], unit: m}
  pressure:    {from: [io.ai1, io.ai2, io.ai3, io.ai4, io.ai5, io.ai6], unit: Pa, scale: 30.5185 Pa}
  temperature: {from: [io.ai7], unit: K, scale: 0.01 K}
  true_q:      {from: [lab1.2000.1, lab1.2000.2, lab1.2000.3], unit: m}
  true_qdot:   {from: [lab1.2000.4, lab1.2000.5, lab1.2000.6], unit: m/s}
  true_p:      {from: [lab2.2000.1, lab2.2000.2, lab2.2000.3], unit: m}
