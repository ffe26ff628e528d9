// The every-Nth-step content filter (dds/step_filter.hpp): what a decimated
// recorder's reader gets, and which side filtered it. A writer with an
// infinite liveliness lease (the lockstep loop) filters for the reader and
// never sends the skipped steps; one with a finite lease (the plant topics in
// real time) sends everything and the reader filters. In one process, on domain 138.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

#include <fastdds/dds/core/StackAllocatedSequence.hpp>

#include "drivebench/config/config.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/topics.hpp"
#include "in_process_dds.hpp"

using namespace drivebench;
namespace bus = drivebench::dds;
using namespace drivebench::testing;
using namespace std::chrono_literals;

namespace {

config::ScenarioConfig scenario(config::TimingMode mode) {
  config::ScenarioConfig s = in_process_scenario(138);
  config::set_mode(s, mode);
  return s;
}

eprosima::fastrtps::rtps::SerializedPayload_t serialized(std::uint64_t seq) {
  msg::Measurements m;
  m.header().seq(seq);
  msg::MeasurementsPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(&m, &payload));
  return payload;
}

/// Writes seq 0..steps-1 and returns the seqs the reader got (waits until the last multiple arrived).
template <class Msg>
std::vector<std::uint64_t> decimated_delivery(bus::Writer<Msg>& w, bus::Reader<Msg>& r, std::uint64_t steps, std::uint64_t every) {
  EXPECT_TRUE(bus::wait_matched({{[&] { return w.matched(); }, 1}, {[&] { return r.matched(); }, 1}}, 10s));
  std::vector<std::uint64_t> got;
  Msg m;
  for (std::uint64_t k = 0; k < steps; ++k) {
    m.header().seq(k);
    EXPECT_TRUE(w.write(m));
    std::this_thread::sleep_for(200us);  // a best-effort reader must not drop in a burst
  }
  const std::uint64_t last = (steps - 1) / every * every;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((got.empty() || got.back() < last) && std::chrono::steady_clock::now() < deadline) {
    if (r.take(m)) got.push_back(m.header().seq());
    else r.wait(100ms);
  }
  return got;
}

std::vector<std::uint64_t> multiples(std::uint64_t steps, std::uint64_t every) {
  std::vector<std::uint64_t> v;
  for (std::uint64_t k = 0; k < steps; k += every) v.push_back(k);
  return v;
}

struct FilterCounts {
  std::uint64_t writer_evaluated, writer_passed, reader_evaluated, reader_passed;
};

/// `writer_node` writes seq 0..steps-1 of Msg, a recorder's reader filtered to
/// every `every`th step takes them; checks it got exactly the multiples, and
/// returns what each participant's filters evaluated. Intraprocess delivery is
/// off, so the two participants meet as the components do, in separate processes
/// (within one, Fast DDS 2.9 hands a sample to a local reader directly and
/// leaves the filter to it).
template <class Msg>
FilterCounts filtered_delivery(config::TimingMode mode, const std::string& writer_node, std::uint64_t steps, std::uint32_t every) {
  EXPECT_TRUE(intraprocess_delivery_off());
  const auto s = scenario(mode);
  bus::Participant writer_side(bus::participant_options(s, writer_node));
  bus::Participant reader_side(bus::participant_options(s, "recorder"));
  auto w = writer_side.writer<Msg>(bus::topic_name<Msg>(s.drive), bus::TopicClass::Loop);
  auto r = reader_side.reader<Msg>(bus::topic_name<Msg>(s.drive), bus::TopicClass::Record, every);
  EXPECT_EQ(decimated_delivery(w, r, steps, every), multiples(steps, every));
  return {writer_side.step_filter().evaluated(), writer_side.step_filter().passed(), reader_side.step_filter().evaluated(),
          reader_side.step_filter().passed()};
}

}  // namespace

TEST(StepFilter, ReadsTheHeaderSeqAndRefusesABadExpression) {
  for (std::uint64_t seq : {0ull, 7ull, 123456789012ull}) EXPECT_EQ(bus::serialized_seq(serialized(seq)), seq);
  eprosima::fastrtps::rtps::SerializedPayload_t tiny(8);
  tiny.length = 8;
  EXPECT_FALSE(bus::serialized_seq(tiny).has_value());

  bus::StepFilterFactory factory;
  eprosima::fastdds::dds::IContentFilter* filter = nullptr;
  eprosima::fastdds::dds::StackAllocatedSequence<const char*, 1> parameters;
  const eprosima::fastdds::dds::IContentFilterFactory::ParameterSeq& no_parameters = parameters;
  using RC = eprosima::fastrtps::types::ReturnCode_t;
  for (const char* bad : {"0", "", "ten", "10 ", "-3"})
    EXPECT_EQ(factory.create_content_filter(bus::kStepFilterClass, "t", nullptr, bad, no_parameters, filter), RC::RETCODE_BAD_PARAMETER) << bad;
  EXPECT_EQ(factory.create_content_filter("OTHER", "t", nullptr, "10", no_parameters, filter), RC::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(filter, nullptr);
  ASSERT_EQ(factory.create_content_filter(bus::kStepFilterClass, "t", nullptr, bus::step_filter_expression(10).c_str(), no_parameters, filter), RC::RETCODE_OK);
  ASSERT_NE(filter, nullptr);
  const eprosima::fastdds::dds::IContentFilter::FilterSampleInfo info{};
  const eprosima::fastrtps::rtps::GUID_t reader{};
  EXPECT_TRUE(filter->evaluate(serialized(0), info, reader));
  EXPECT_FALSE(filter->evaluate(serialized(9), info, reader));
  EXPECT_TRUE(filter->evaluate(serialized(30), info, reader));
  EXPECT_TRUE(filter->evaluate(tiny, info, reader));  // no header: the reader decides
  EXPECT_EQ(factory.evaluated(), 4u);
  EXPECT_EQ(factory.passed(), 3u);
  EXPECT_EQ(factory.delete_content_filter(bus::kStepFilterClass, filter), RC::RETCODE_OK);
}

TEST(StepFilter, LockstepWritersSendOnlyEveryNthStep) {
  const auto c = filtered_delivery<msg::Estimate>(config::TimingMode::Lockstep, "controller", 95, 10);
  // The writer evaluated every sample for the filtered reader; the reader had nothing left to filter.
  EXPECT_EQ(c.writer_evaluated, 95u);
  EXPECT_EQ(c.writer_passed, 10u);
  EXPECT_EQ(c.reader_evaluated, 0u);
}

TEST(StepFilter, AFiniteLeaseLeavesTheFilterToTheReader) {
  // Real time: the plant topics carry the 0.5 s failover lease, and Fast DDS
  // 2.9 filters on the writer only when the lease is infinite.
  const auto c = filtered_delivery<msg::Measurements>(config::TimingMode::Realtime, "plant", 40, 4);
  EXPECT_EQ(c.writer_evaluated, 0u);
  EXPECT_EQ(c.reader_evaluated, 40u);
  EXPECT_EQ(c.reader_passed, 10u);
}
