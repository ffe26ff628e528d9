#pragma once
// Every Nth control step of a loop topic, filtered where the samples are
// written. A decimated recorder (`recording: decimation:`) used to receive
// every sample and drop N-1 of N; with this content filter a writer whose
// liveliness lease is infinite (every lockstep writer, and the best-effort
// loop writers other than the plant's) evaluates it for that reader and does
// not send the skipped steps at all. Writers with a finite lease (the plant
// topics in real time) send everything, and so does any writer to a reader in
// its own process (Fast DDS 2.9's intraprocess delivery); the reader then
// applies the same filter itself, so it sees the same samples either way.
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

namespace drivebench::dds {

/// Filter class of the custom factory every drivebench participant registers.
inline constexpr const char* kStepFilterClass = "DRIVEBENCH_EVERY_NTH_STEP";

/// The filter expression for "header.seq % every == 0" (the decimation as text).
std::string step_filter_expression(std::uint32_t every);

/// header.seq of a serialized loop sample (LoopHeader is the first member of
/// every loop type; plain CDR, either byte order); nullopt if it is too short.
std::optional<std::uint64_t> serialized_seq(const eprosima::fastrtps::rtps::SerializedPayload_t& payload);

/// One per participant: Fast DDS asks the writer's participant for the
/// factory named in a matched reader's filter, and the reader's for its own.
class StepFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name, const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name, eprosima::fastdds::dds::IContentFilter* filter_instance) override;

  /// Samples this participant's filters evaluated, and how many of them they let through.
  std::uint64_t evaluated() const { return evaluated_.load(std::memory_order_relaxed); }
  std::uint64_t passed() const { return passed_.load(std::memory_order_relaxed); }

 private:
  class EveryNth;
  std::atomic<std::uint64_t> evaluated_{0}, passed_{0};
};

}  // namespace drivebench::dds
