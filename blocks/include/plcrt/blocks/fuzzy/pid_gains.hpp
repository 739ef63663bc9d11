#pragma once
// The fuzzy gain scheduler of seed 000 §4.1: dKp, dKi, dKd from the normalised error e and its rate
// de through three 49-rule tables (seed 000 Tables 2-4, defects decided in pid_gains.cpp), Mamdani
// min/max with centroid defuzzification.
#include <array>

#include "plcrt/blocks/fuzzy/fis.hpp"

namespace plcrt::fuzzy {

// Term labels in universe order; index k has its peak at k - 3 on the input universe [-3, 3].
inline constexpr std::array<const char*, 7> kPidTerms = {"NB", "NM", "NS", "ZO", "PS", "PM", "PB"};
using PidTable = std::array<std::array<const char*, 7>, 7>;  // [e term][de term] -> output term
const PidTable& dkp_table();
const PidTable& dki_table();
const PidTable& dkd_table();

// The rule base: inputs e, de on [-3, 3] with seven triangles (peaks -3..3, unit spacing, the end
// terms shoulders at the range edges); outputs dkp, dki, dkd on the normalised universe [-1, 1]
// with seven triangles (peaks at -1, -2/3, ..., 1); 49 rules, each with all three consequents.
FisSpec pid_gain_fis();

}  // namespace plcrt::fuzzy
