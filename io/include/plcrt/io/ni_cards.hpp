#pragma once
// The NI c-RIO C-Series cards of seed 000 as loopback modules: each card's converter is modelled
// exactly (devices/daq.hpp) and its terminals are wired back into the diagram, so the device
// models can be tested through the executor and a diagram can exercise a card without hardware.
// - ni.9263: outputs ao0..ao3 [V] (diagram -> DAC); inputs ao0_rb..ao3_rb [V]: the voltage the
//   DAC produced (code * LSB, saturated), read back at the next scan.
// - ni.9215: outputs ai0_src..ai3_src [V]: the voltage on the terminals (diagram -> card);
//   inputs ai0..ai3 [V]: the ADC reading (optional seeded noise, quantized, saturated), all four
//   sampled at the same instant (simultaneous sampling).
// - ni.9411: outputs di_src [V] x6 (terminal levels) and enc_src [m] (the encoder scale
//   position); inputs di [1] x6 (single-ended thresholds 0.8 V / 2 V; between them the previous
//   level is held and the channel reports out of range), count [1] (X4 quadrature counter) and
//   position [m] = count * resolution.
#include "plcrt/runtime/io_module.hpp"

namespace plcrt {

IoModuleType ni9215_type();
IoModuleType ni9263_type();
IoModuleType ni9411_type();

}  // namespace plcrt
