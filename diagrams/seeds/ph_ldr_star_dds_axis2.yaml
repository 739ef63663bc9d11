# Axis 2 of the four-runtime PH-LDR star (ph_ldr_star_dds_coordinator.yaml): seed 000's fuzzy-PID +
# NNPC position loop of one rod-less cylinder (data/ph_ldr_axis.yaml, Fig. 4),
# fed by the coordinator's joint reference rho_2, encoder position q_2 and temperature, its
# valve command sent back. The link to the coordinator is watched by the subscriber's deadline:
# a coordinator that stops sending faults this runtime.
plcrt: 1
name: ph_ldr_star_axis2
doc: PH-LDR star (seed 000 §5.1), axis 2 of a four-runtime controller (fuzzy-PID + NNPC)
period: 1 ms
duration: 13 s

subsystems:
  axis: {include: data/ph_ldr_axis.yaml}

blocks:
  j: {type: signal.demux, sizes: [1, 1, 1, 1, 1, 1, 1], in: coord.values, doc: "rho_1..3, q_1..3, temperature [degC]"}
  precomp: {type: math.constant, value: [2], doc: "pre-compensation: 2 NNPC (the paper's controller)"}
  ax: {type: axis, in: {rho: j.y2, q: j.y5, temp: j.y7, precomp: precomp.y}, net: {include: data/nnpc_axis2.yaml}}

io:
  # Lockstep runs (--set coord.wait=10s) take the coordinator's scan k at scan k (lag 0).
  # A reference older than 10 ms (10 scans) faults this axis: its valve command goes to 5 V.
  coord: {type: dds.subscribe, topic: ph_ldr_star_joint, width: 7, deadline: 10 ms, lag: 0, fault_policy: fault}
  to_coord: {type: dds.publish, topic: ph_ldr_star_v2, deadline: 10 ms, in: {values: ax.v}, safe_values: 5}
