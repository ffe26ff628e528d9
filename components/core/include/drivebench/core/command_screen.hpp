#pragma once
// The plant's screen of incoming inverter commands (garbage on
// command topics): every command is classified before it may reach the
// inverter, and each kind of rejection is counted.
//   content: a duty that is NaN/infinite or outside [0, 1], a switching state
//     other than 0/1, an unknown kind -- the plant trips on these (the writer
//     is broken), see Plant's kFaultBadCommand;
//   sequence (checked only for valid content): seq not newer than the last accepted command (a replayed or
//     reordered sample) or newer than the step the plant has published (no
//     controller can have computed it) -- ignored, the last command holds.
#include <cstdint>

#include "drivebench/core/plant.hpp"

namespace drivebench::core {

enum class CommandVerdict : std::uint8_t { Accepted = 0, NonFiniteDuty, DutyOutOfRange, InvalidSwitchingState, UnknownKind, StaleSeq, FutureSeq };

/// Counts per verdict since reset.
struct CommandCounts {
  std::uint64_t accepted = 0;
  std::uint64_t non_finite_duty = 0;
  std::uint64_t duty_out_of_range = 0;
  std::uint64_t invalid_switching_state = 0;
  std::uint64_t unknown_kind = 0;
  std::uint64_t stale_seq = 0;
  std::uint64_t future_seq = 0;
  std::uint64_t rejected() const {
    return non_finite_duty + duty_out_of_range + invalid_switching_state + unknown_kind + stale_seq + future_seq;
  }
};

/// Short name of a verdict ("nan_duty", "stale_seq", ...), as counted in status.
const char* verdict_name(CommandVerdict v);
/// True for the verdicts about the command's content (the plant trips on them).
inline bool is_content_fault(CommandVerdict v) {
  return v == CommandVerdict::NonFiniteDuty || v == CommandVerdict::DutyOutOfRange || v == CommandVerdict::InvalidSwitchingState ||
         v == CommandVerdict::UnknownKind;
}

class CommandScreen {
 public:
  void reset();
  /// `seq`: the command's step; `published_step`: the newest measurement the plant published.
  CommandVerdict step(const InverterCommand& cmd, std::uint64_t seq, std::uint64_t published_step);
  const CommandCounts& counts() const { return counts_; }

 private:
  CommandCounts counts_;
  bool any_ = false;
  std::uint64_t last_accepted_ = 0;
};

}  // namespace drivebench::core
