#pragma once
// `emulator.cylinder`: one rod-less pneumatic cylinder with its valve, sensors and cards, as the
// controller would see the real rig. Inside, per base period (the executor's scan):
//   write(): valve_cmd -> card DAC (NI 9263 for the MPYE; the 12-bit DAC of seed 002 for the
//            current valve) -> latched command
//   read():  `substeps` fixed steps of: valve (dither, hysteresis, spool) -> ISO 6358 ports ->
//            cylinder RK4 (physics/cylinder.hpp) -> pressure-sensor lag; then the sensors are
//            sampled: encoder -> NI 9411 counter -> `position`; SDE1 -> NI 9215 -> `p_a`, `p_b`;
//            Pt100 -> `temperature`.
// The physics advances from t_(k-1) to t_k with the command latched at the end of scan k-1, so
// the loop through the machine has the one-scan delay a real card set has. Ground truth is on
// the `true_*` channels, for metrics only: a controller must read the sensor channels (a real
// rig module, later the CANopen backend, exposes the same sensor names and no `true_*`).
#include <cstdint>

#include "plcrt/io/devices/current_valve.hpp"
#include "plcrt/io/devices/daq.hpp"
#include "plcrt/io/devices/mpye.hpp"
#include "plcrt/io/devices/noise.hpp"
#include "plcrt/io/devices/sensors.hpp"
#include "plcrt/io/module_base.hpp"
#include "plcrt/io/physics/cylinder.hpp"

namespace plcrt {

class EmulatorCylinder final : public ModuleBase {
 public:
  EmulatorCylinder(const ParamSet& p, const IoContext& ctx, Diagnostics& d);
  static IoModuleType type();

  std::vector<std::pair<std::string, std::string>> derived() const override;

  // For tests and benchmarks (not on the scan path of a diagram).
  const phys::CylinderState& state() const { return x_; }
  const phys::CylinderParams& cylinder() const { return cyl_; }
  const phys::CylinderInputs& inputs() const { return env_; }
  double centre_pressure() const { return p_centre_; }
  double applied_command() const { return u_; }
  bool current_valve() const { return current_; }

 protected:
  void sample(const ScanInfo& si) override;
  void apply(const ScanInfo& si) override;
  void on_reset() override;

 private:
  phys::CylinderParams cyl_;
  phys::CylinderInputs env_;
  phys::CylinderState x0_, x_;
  bool current_ = false;
  dev::MpyeValve mpye_;
  dev::CurrentValve cvalve_;
  dev::Converter dac_, adc_;
  dev::QuadratureEncoder enc_;
  dev::PressureSensor ps_a_, ps_b_;
  dev::TemperatureSensor ts_;
  dev::Noise noise_;
  int substeps_ = 10;
  double period_ = 0.001, h_ = 1e-4;
  double p_centre_ = 0;
  double u_ = 0, u_safe_ = 0;
  bool started_ = false;
  // channels
  int c_cmd_, c_pos_, c_pa_, c_pb_, c_temp_, c_tpos_, c_tvel_, c_tpa_, c_tpb_, c_tcmd_, c_tspool_, c_tpmin_, c_tpmax_;
};

}  // namespace plcrt
