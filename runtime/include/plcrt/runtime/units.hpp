#pragma once
// Quantities with units in diagram text: "1 ms", "670 mm", "6 bar", "24 degC", "3.5 kgf" or plain
// SI numbers. Every parameter declares the unit it takes (its SI unit, like "s", "m", "Pa", "K",
// "rad", "m/s", "N*s/m", or "1" for dimensionless); a quantity converts to that SI unit and its
// dimension is checked. Temperatures are kelvin in SI; "degC" is an affine unit that converts
// (only when alone, not inside a compound like "degC/s").
#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace plcrt {

// Exponents of m, kg, s, A, K, mol, cd, rad (rad kept apart so that "deg" cannot slip into a
// length; a plain number is accepted for a rad parameter).
struct Dimension {
  std::array<int, 8> e{};
  bool operator==(const Dimension&) const = default;
  std::string str() const;
};

// Pressure reference of a unit: "barg" and "Pa(g)" are gauge (relative to the standard
// atmosphere), "bara" and "Pa(a)" absolute, "bar" and "Pa" say nothing (the parameter's
// convention applies, or it is a difference).
enum class PressureRef { None, Gauge, Absolute };

struct UnitValue {
  double scale = 1.0;   // SI = scale * value + offset
  double offset = 0.0;
  Dimension dim;
  PressureRef ref = PressureRef::None;
};

// The standard atmosphere [Pa] (ISO 2533) that separates gauge from absolute pressure.
inline constexpr double kStandardAtmosphere = 101325.0;

// The declared unit of a parameter that takes values in the unit of the signal it sets or
// bounds (a setpoint, a limit): any quantity is accepted and converted to SI, a plain number is
// SI, and all such values of one block must share one dimension.
inline constexpr const char* kSignalUnit = "any";

// The SI unit of a dimension as people write it ("m", "Pa", "m/s", "N"), or Dimension::str().
std::string si_unit_name(const Dimension& d);

// The SI unit name of the unit written after the number in `text` ("300 mm" -> "m"), "" for a
// plain number or text that is not a quantity.
std::string quantity_si_unit(const std::string& text);

// Parses a unit expression ("mm", "m/s^2", "N*s/m", "bar", "1"). nullopt when unknown; `error`
// then says which symbol.
std::optional<UnitValue> parse_unit(const std::string& unit, std::string* error = nullptr);

// Parses "number [unit]" and converts it to the SI unit `target`. A bare number is taken as SI.
// On failure returns false and writes a message (what was found, what was expected).
bool parse_quantity(const std::string& text, const std::string& target, double& si_out,
                    std::string& error);

// A time as a whole number of scans, round(seconds / period), for dead times, task divisors
// and run lengths. False with `error` completing a sentence that starts with the thing's name
// ("is 1e+300 s, 1e+303 scans of 0.001 s; at most ... are accepted") when the time is not finite,
// negative, or more than max_scans scans; never an integer overflow.
bool whole_scans(double seconds, double period, std::int64_t max_scans, std::int64_t& out, std::string& error);
// The longest run `sim` and `test` accept: 10^10 scans (116 days at 1 ms, hours of CPU).
inline constexpr std::int64_t kMaxRunScans = 10'000'000'000;
// The shortest base period accepted [s]: no scan cycle runs faster than 1 ns.
inline constexpr double kMinPeriod = 1e-9;
// The longest base period accepted [s]: an hour. A scan cycle slower than that is not a control
// loop, and the virtual clock's k T stays exact in integer nanoseconds far beyond any run.
inline constexpr double kMaxPeriod = 3600.0;
std::string format_seconds(double s);  // "0.001 s"
std::string format_count(double n);    // "1000", "1e+303"

// Human list of units accepted for a target, e.g. for "s": "s, ms, us, ns, min, h".
std::string unit_examples(const std::string& target);

}  // namespace plcrt
