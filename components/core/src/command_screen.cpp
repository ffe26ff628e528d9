#include "drivebench/core/command_screen.hpp"

#include <cmath>

namespace drivebench::core {

const char* verdict_name(CommandVerdict v) {
  switch (v) {
    case CommandVerdict::Accepted: return "accepted";
    case CommandVerdict::NonFiniteDuty: return "nan_duty";
    case CommandVerdict::DutyOutOfRange: return "duty_out_of_range";
    case CommandVerdict::InvalidSwitchingState: return "invalid_switching_state";
    case CommandVerdict::UnknownKind: return "unknown_kind";
    case CommandVerdict::StaleSeq: return "stale_seq";
    case CommandVerdict::FutureSeq: return "future_seq";
  }
  return "?";
}

void CommandScreen::reset() {
  counts_ = {};
  any_ = false;
  last_accepted_ = 0;
}

CommandVerdict CommandScreen::step(const InverterCommand& cmd, std::uint64_t seq, std::uint64_t published_step) {
  // Content first: a corrupt command is evidence of a broken writer whatever its seq.
  CommandVerdict v = CommandVerdict::Accepted;
  if (cmd.kind == InverterCommand::Kind::Duty) {
    for (int k = 0; k < 3 && v == CommandVerdict::Accepted; ++k) {
      if (!std::isfinite(cmd.duty[k])) v = CommandVerdict::NonFiniteDuty;
      else if (cmd.duty[k] < 0.0 || cmd.duty[k] > 1.0) v = CommandVerdict::DutyOutOfRange;
    }
  } else if (cmd.kind == InverterCommand::Kind::Switching) {
    for (auto s : cmd.switches)
      if (s > 1) v = CommandVerdict::InvalidSwitchingState;
  } else {
    v = CommandVerdict::UnknownKind;
  }
  if (v == CommandVerdict::Accepted) {
    if (seq > published_step) v = CommandVerdict::FutureSeq;
    else if (any_ && seq <= last_accepted_) v = CommandVerdict::StaleSeq;
  }
  switch (v) {
    case CommandVerdict::Accepted:
      ++counts_.accepted;
      any_ = true;
      last_accepted_ = seq;
      break;
    case CommandVerdict::NonFiniteDuty: ++counts_.non_finite_duty; break;
    case CommandVerdict::DutyOutOfRange: ++counts_.duty_out_of_range; break;
    case CommandVerdict::InvalidSwitchingState: ++counts_.invalid_switching_state; break;
    case CommandVerdict::UnknownKind: ++counts_.unknown_kind; break;
    case CommandVerdict::StaleSeq: ++counts_.stale_seq; break;
    case CommandVerdict::FutureSeq: ++counts_.future_seq; break;
  }
  return v;
}

}  // namespace drivebench::core
