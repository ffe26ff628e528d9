#include "drivebench/dds/step_filter.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <charconv>
#include <cstring>

namespace drivebench::dds {

namespace fdds = eprosima::fastdds::dds;

std::string step_filter_expression(std::uint32_t every) { return std::to_string(every); }

std::optional<std::uint64_t> serialized_seq(const eprosima::fastrtps::rtps::SerializedPayload_t& payload) {
  // 4 bytes of encapsulation header (representation id, big-endian on the
  // wire: 0x0000 CDR_BE, 0x0001 CDR_LE), then the uint64 seq at offset 0 of
  // the body, so already aligned.
  constexpr std::size_t kHeader = 4;
  if (payload.data == nullptr || payload.length < kHeader + sizeof(std::uint64_t)) return std::nullopt;
  const bool little_endian = (payload.data[1] & 0x01) != 0;
  std::uint64_t seq = 0;
  for (std::size_t i = 0; i < sizeof(std::uint64_t); ++i) {
    const std::uint64_t byte = payload.data[kHeader + (little_endian ? i : sizeof(std::uint64_t) - 1 - i)];
    seq |= byte << (8 * i);
  }
  return seq;
}

class StepFilterFactory::EveryNth final : public fdds::IContentFilter {
 public:
  EveryNth(std::uint32_t every, StepFilterFactory& counts) : every_(every), counts_(counts) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    counts_.evaluated_.fetch_add(1, std::memory_order_relaxed);
    const auto seq = serialized_seq(payload);
    // A sample without a header is let through: the reader decides what it is.
    const bool pass = !seq || *seq % every_ == 0;
    if (pass) counts_.passed_.fetch_add(1, std::memory_order_relaxed);
    return pass;
  }

 private:
  std::uint32_t every_;
  StepFilterFactory& counts_;
};

StepFilterFactory::ReturnCode_t StepFilterFactory::create_content_filter(const char* filter_class_name, const char*, const fdds::TopicDataType*,
                                                                         const char* filter_expression, const ParameterSeq&,
                                                                         fdds::IContentFilter*& filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, kStepFilterClass) != 0 || filter_expression == nullptr)
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  std::uint32_t every = 0;
  const char* end = filter_expression + std::strlen(filter_expression);
  const auto [ptr, ec] = std::from_chars(filter_expression, end, every);
  if (ec != std::errc{} || ptr != end || every == 0) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  // Fast DDS hands back the instance it holds when a reader's filter changes.
  delete static_cast<EveryNth*>(filter_instance);
  filter_instance = new EveryNth(every, *this);
  return ReturnCode_t::RETCODE_OK;
}

StepFilterFactory::ReturnCode_t StepFilterFactory::delete_content_filter(const char*, fdds::IContentFilter* filter_instance) {
  delete static_cast<EveryNth*>(filter_instance);
  return ReturnCode_t::RETCODE_OK;
}

}  // namespace drivebench::dds
