#pragma once
// Checks of a lockstep run file in which an operator (`drivebench ref`, the
// dashboard) set the speed reference through the scenario player.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "drivebench/record/h5_reader.hpp"

namespace drivebench::testing {

/// Returns k0, the first step whose reference is not the scenario's (the
/// reference of step 0), after checking (gtest failures otherwise): the
/// reference table holds every step in order; from k0 on the reference moves
/// towards `target` by at most `max_change` per step, reaches it exactly and
/// holds it to the end; at every step k the controller used the reference of
/// step k - 1 (the lockstep order), so the operator's value is in force from
/// step k0 + 1, as recorded.
inline std::optional<std::size_t> check_operator_takeover(const record::H5Reader& f, double target,
                                                          double max_change = std::numeric_limits<double>::infinity()) {
  const auto seq = f.read_u64("drive0/reference", "seq");
  const auto ref = f.read_f64("drive0/reference", "speed");
  const auto cmd_seq = f.read_u64("drive0/inverter_command", "seq");
  const auto used = f.read_f64("drive0/inverter_command", "speed_reference");
  EXPECT_GT(ref.size(), 10u);
  EXPECT_EQ(seq.size(), ref.size());
  for (std::size_t i = 0; i < seq.size(); ++i)
    if (seq[i] != i) {
      ADD_FAILURE() << "reference row " << i << " holds step " << seq[i];
      return std::nullopt;
    }
  std::size_t k0 = 0;
  while (k0 < ref.size() && ref[k0] == ref[0]) ++k0;
  if (k0 == ref.size() || ref[0] == target) {
    ADD_FAILURE() << "the reference never left the scenario's " << ref[0] << " rad/s for " << target << " rad/s";
    return std::nullopt;
  }
  std::size_t reached = ref.size();
  for (std::size_t k = k0; k < ref.size(); ++k) {
    const double prev = ref[k - 1];
    if (std::fabs(ref[k] - prev) > max_change * (1 + 1e-9) || std::fabs(target - ref[k]) > std::fabs(target - prev)) {
      ADD_FAILURE() << "step " << k << ": reference " << prev << " -> " << ref[k] << " rad/s does not ramp towards " << target;
      return std::nullopt;
    }
    if (reached == ref.size() && ref[k] == target) reached = k;
    if (reached < k && ref[k] != target) {
      ADD_FAILURE() << "step " << k << ": reference " << ref[k] << " rad/s left the set-point " << target;
      return std::nullopt;
    }
  }
  EXPECT_LT(reached, ref.size()) << "the reference never reached " << target << " rad/s exactly (last " << ref.back() << ")";
  EXPECT_EQ(cmd_seq.size(), used.size());
  std::size_t compared = 0;
  for (std::size_t i = 1; i < cmd_seq.size() && i < used.size(); ++i) {
    if (cmd_seq[i] != i || i - 1 >= ref.size()) continue;
    ++compared;
    if (used[i] != ref[i - 1]) {
      ADD_FAILURE() << "step " << i << ": the controller used " << used[i] << " rad/s, the reference of step " << i - 1 << " was " << ref[i - 1];
      return std::nullopt;
    }
  }
  EXPECT_GE(compared + 1, ref.size()) << "inverter commands of every step";
  return k0;
}

}  // namespace drivebench::testing
