# The NI c-RIO cards of seed 000 in loopback form: a sine on an NI 9263 output, read back as the
# DAC produced it; the same sine on an NI 9215 input; a ramp counted by the NI 9411 encoder
# counter. The metrics show the quantization errors (bounded by half an LSB / one count).
plcrt: 1
name: card_loopback
doc: NI 9263 / 9215 / 9411 loopback modules driven by test signals.
period: 1 ms
duration: 1 s

blocks:
  wave: {type: signal.sine, amplitude: 9.5, frequency: 2 Hz}
  ramp: {type: signal.ramp, slope: 0.1}
  levels: {type: math.constant, value: [0, 0.5, 5, 5, 0, 24]}

io:
  ao:
    type: ni.9263
    in: {ao0: wave.y, ao1: wave.y, ao2: wave.y, ao3: wave.y}
  ai:
    type: ni.9215
    in: {ai0_src: wave.y, ai1_src: wave.y, ai2_src: wave.y, ai3_src: wave.y}
  enc:
    type: ni.9411
    resolution: 1 um
    in: {di_src: levels.y, enc_src: ramp.y}

metrics:
  ao_rb_peak: {max_abs: ao.ao0_rb}
  ai_peak: {max_abs: ai.ai0}
  counted: {final: enc.position}
  health_worst: {max: "ao.health[0]"}
  di2: {final: "enc.di[2]"}
