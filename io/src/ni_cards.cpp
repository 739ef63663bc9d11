#include "plcrt/io/ni_cards.hpp"

#include <cmath>
#include <cstdint>
#include <string>

#include "plcrt/io/devices/daq.hpp"
#include "plcrt/io/devices/noise.hpp"
#include "plcrt/io/module_base.hpp"

namespace plcrt {

namespace {

template <class T>
IoFactory module_factory() {
  return [](const ParamSet& p, const IoContext& c, Diagnostics& d) -> std::unique_ptr<IoModule> {
    const std::size_t before = d.error_count();
    auto m = std::make_unique<T>(p, c, d);
    if (d.error_count() != before) return nullptr;
    return m;
  };
}

class Ni9263 final : public ModuleBase {
 public:
  Ni9263(const ParamSet& p, const IoContext& ctx, Diagnostics& d) : ModuleBase(ctx.instance, p, ctx, d) {
    for (int i = 0; i < 4; ++i) {
      const std::string n = "ao" + std::to_string(i);
      ao_[i] = add_out(n, 1, "V", "analog output " + std::to_string(i) + " (16 bit, +/-10.7 V code range)", 0.0);
    }
    for (int i = 0; i < 4; ++i) {
      const std::string n = "ao" + std::to_string(i) + "_rb";
      rb_[i] = add_in(n, 1, "V", "the voltage ao" + std::to_string(i) + " produced at the previous scan");
    }
    finish_channels(p);
  }

 protected:
  void apply(const ScanInfo&) override {
    for (int i = 0; i < 4; ++i) {
      bool clipped = false;
      out_[i] = dac_.quantize(cmd(ao_[i]), &clipped);
      if (clipped) set_health(ao_[i], Health::OutOfRange);
    }
  }
  void sample(const ScanInfo&) override {
    for (int i = 0; i < 4; ++i) in(rb_[i])[0] = out_[i];
  }
  void on_reset() override {
    for (int i = 0; i < 4; ++i) out_[i] = dac_.quantize(safe_value(ao_[i]));
  }

 private:
  dev::Converter dac_ = dev::ni9263_dac();
  int ao_[4] = {}, rb_[4] = {};
  double out_[4] = {};
};

class Ni9215 final : public ModuleBase {
 public:
  Ni9215(const ParamSet& p, const IoContext& ctx, Diagnostics& d)
      : ModuleBase(ctx.instance, p, ctx, d), noise_(static_cast<std::uint64_t>(p.integer("seed"))), sigma_(p.real("noise")) {
    for (int i = 0; i < 4; ++i) {
      src_[i] = add_out("ai" + std::to_string(i) + "_src", 1, "V", "voltage on terminal ai" + std::to_string(i), 0.0);
    }
    for (int i = 0; i < 4; ++i) {
      ai_[i] = add_in("ai" + std::to_string(i), 1, "V", "ADC reading of ai" + std::to_string(i) + " (16 bit, +/-10.4 V)");
    }
    finish_channels(p);
  }

 protected:
  void apply(const ScanInfo&) override {
    for (int i = 0; i < 4; ++i) v_[i] = cmd(src_[i]);
  }
  void sample(const ScanInfo&) override {
    for (int i = 0; i < 4; ++i) {
      bool clipped = false;
      const double n = sigma_ > 0.0 ? sigma_ * noise_.normal() : 0.0;
      in(ai_[i])[0] = adc_.quantize(v_[i] + n, &clipped);
      if (clipped) set_health(ai_[i], Health::OutOfRange);
    }
  }
  void on_reset() override {
    noise_.reset();
    for (int i = 0; i < 4; ++i) v_[i] = safe_value(src_[i]);
  }

 private:
  dev::Converter adc_ = dev::ni9215_adc();
  dev::Noise noise_;
  double sigma_;
  int src_[4] = {}, ai_[4] = {};
  double v_[4] = {};
};

class Ni9411 final : public ModuleBase {
 public:
  Ni9411(const ParamSet& p, const IoContext& ctx, Diagnostics& d) : ModuleBase(ctx.instance, p, ctx, d) {
    enc_.resolution = p.real("resolution");
    c_di_src_ = add_out("di_src", 6, "V", "levels on terminals DI0..DI5 (single-ended)", 0.0);
    c_enc_src_ = add_out("enc_src", 1, "m", "position of the encoder scale counted on DI0/DI1 (A/B)", 0.0);
    c_di_ = add_in("di", 6, "1", "logic levels of DI0..DI5 (0/1)");
    c_count_ = add_in("count", 1, "1", "X4 quadrature count");
    c_pos_ = add_in("position", 1, "m", "count * resolution");
    finish_channels(p);
  }

 protected:
  void apply(const ScanInfo&) override {
    for (int i = 0; i < 6; ++i) lv_[i] = cmd(c_di_src_, i);
    x_ = cmd(c_enc_src_);
  }
  void sample(const ScanInfo&) override {
    for (int i = 0; i < 6; ++i) {
      if (lv_[i] >= th_.high_min) level_[i] = 1.0;
      else if (lv_[i] <= th_.low_max) level_[i] = 0.0;
      else set_health(c_di_, Health::OutOfRange);  // undefined band: keep the previous level
      in(c_di_)[static_cast<std::size_t>(i)] = level_[i];
    }
    const std::int64_t c = enc_.count(x_);
    in(c_count_)[0] = static_cast<double>(c);
    in(c_pos_)[0] = enc_.position(c);
  }
  void on_reset() override {
    for (int i = 0; i < 6; ++i) { lv_[i] = 0.0; level_[i] = 0.0; }
    x_ = 0.0;
  }

 private:
  dev::QuadratureEncoder enc_;
  dev::DigitalThreshold th_;
  int c_di_src_, c_enc_src_, c_di_, c_count_, c_pos_;
  double lv_[6] = {}, level_[6] = {};
  double x_ = 0.0;
};

void add_common(IoModuleType& t) {
  for (auto& c : ModuleBase::common_params("safe")) t.params.push_back(std::move(c));
}

}  // namespace

IoModuleType ni9263_type() {
  IoModuleType t;
  t.name = "ni.9263";
  t.summary = "NI 9263 analog output card (4 ch, 16 bit, +/-10 V), loopback form";
  t.doc = "Four analog outputs ao0..ao3 [V], quantized to the card's 16-bit code (LSB 21.4 V / 2^16 = 326.5 uV, "
          "codes -32768..32767, so the output saturates at -10.7 / +10.6997 V and reports out of range). The produced "
          "voltage reads back on ao<i>_rb at the next scan (loopback). Safe values: safe_ao<i>.";
  t.reference = "NI 9263: 4 ch AO, +/-10 V, 16 bit [S47], nominal range +/-10.7 V [S22], binary conversion [S20] (docs/devices.md)";
  for (int i = 0; i < 4; ++i) t.params.push_back(ModuleBase::safe_param("ao" + std::to_string(i), "V", "0 V"));
  add_common(t);
  t.example = {};
  t.factory = module_factory<Ni9263>();
  return t;
}

IoModuleType ni9215_type() {
  IoModuleType t;
  t.name = "ni.9215";
  t.summary = "NI 9215 analog input card (4 ch, 16 bit, +/-10 V, simultaneous), loopback form";
  t.doc = "Four simultaneously sampled analog inputs ai0..ai3 [V]: the voltage driven on ai<i>_src (by the diagram, "
          "at the previous scan) plus optional seeded white noise, quantized to 16 bits over the nominal +/-10.4 V "
          "(LSB 20.8 V / 2^16 = 317.4 uV); beyond the code range the reading saturates and the channel reports out of "
          "range.";
  t.reference = "NI 9215: 4 ch, +/-10 V, 16 bit, simultaneous [S21], [S47]; nominal range +/-10.4 V [S22], span [S19] (docs/devices.md)";
  t.params = {real_param("noise", "V", "standard deviation of the input noise (the NI accuracy figures were not found)").def("0 V").at_least(0),
              int_param("seed", "seed of the noise").def("1").at_least(0)};
  for (int i = 0; i < 4; ++i) t.params.push_back(ModuleBase::safe_param("ai" + std::to_string(i) + "_src", "V", "0 V"));
  add_common(t);
  t.example = {};
  t.factory = module_factory<Ni9215>();
  return t;
}

IoModuleType ni9411_type() {
  IoModuleType t;
  t.name = "ni.9411";
  t.summary = "NI 9411 digital input card (6 DI) with quadrature encoder counting, loopback form";
  t.doc = "Six digital inputs with the single-ended thresholds of the card (low <= 0.8 V, high >= 2 V; in between the "
          "previous level is held and `di` reports out of range), and an X4 quadrature counter on DI0/DI1: "
          "count = floor(x / resolution) of the encoder scale position driven on enc_src, position = count * resolution.";
  t.reference = "NI 9411 specifications [S17], quadrature encoders on NI 9411 [S18a/b]; 1 um encoders of seed 000 (docs/devices.md)";
  t.params = {real_param("resolution", "m", "encoder edge spacing (X4)").def("1 um").above(0)};
  add_common(t);
  t.example = {};
  t.factory = module_factory<Ni9411>();
  return t;
}

}  // namespace plcrt
