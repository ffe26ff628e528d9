// The DDS side of the loop path: converting core structs to the
// loop messages, serialising them into a payload and back, and converting
// back allocates nothing after start. The generated constructors of
// fastddsgen 2.3 used to register the TypeObjects on every construction
// (string allocations under a lock, ~2 us a message);
// idl/strip_constructor_registration.cmake removes that, and this test keeps
// it removed. The TypeObjects must still be there for discovery.
#include <gtest/gtest.h>

#include <fastrtps/types/TypeObjectFactory.h>

#include "../common/allocation_counter.hpp"
#include "drivebench/dds/topics.hpp"

using namespace drivebench;
namespace bus = drivebench::dds;
using drivebench::test::allocations_in;

namespace {

/// Serialise `m` into `payload` and back into `out`, as a writer and a reader
/// would. The type support lives as long as the writer's topic (its
/// constructor allocates the type name).
template <class Msg>
bool round_trip(const Msg& m, eprosima::fastrtps::rtps::SerializedPayload_t& payload, Msg& out) {
  static typename bus::TopicType<Msg>::PubSub type;
  return type.serialize(const_cast<Msg*>(&m), &payload) && type.deserialize(&payload, &out);
}

}  // namespace

TEST(MessagePath, ConstructingALoopMessageAllocatesNothing) {
  double sink = 0.0;
  EXPECT_EQ(allocations_in([&] {
              for (int k = 0; k < 1000; ++k) {
                msg::LoopHeader h;
                msg::Measurements m;
                msg::PlantTruth t;
                msg::Estimate e;
                msg::InverterCommand c;
                msg::LoadCommand l;
                msg::Reference r;
                sink += h.sim_time() + m.v_dc() + t.te() + e.te() + c.header().sim_time() + l.torque() + r.speed();
              }
            }),
            0);
  EXPECT_EQ(sink, 0.0);
}

TEST(MessagePath, TenThousandStepsOfConversionAndSerialisationAllocateNothing) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(4096);
  msg::Measurements m_in;
  msg::Estimate e_in;
  msg::InverterCommand c_in;
  msg::LoadCommand l_in;
  msg::Reference r_in;
  msg::PlantTruth t_in;
  core::PlantMeasurement pm;
  pm.i_abc = {1.0, -0.5, -0.5};
  core::EstimatorOutput eo;
  eo.omega_m = 120.0;
  core::ControllerOutput co;
  core::ControllerInput ci;
  core::PlantTruth pt;
  bool ok = true;
  double sum = 0.0;
  auto step = [&](std::uint64_t k) {
    const msg::LoopHeader h = bus::make_header(k, k, 1e-4 * static_cast<double>(k));
    ok &= round_trip(bus::to_msg(pm, h), payload, m_in);
    ok &= round_trip(bus::to_msg(pt, h), payload, t_in);
    ok &= round_trip(bus::to_msg(eo, h), payload, e_in);
    ok &= round_trip(bus::to_msg(co, ci, h), payload, c_in);
    ok &= round_trip(bus::load_to_msg(0.5, h), payload, l_in);
    ok &= round_trip(bus::reference_to_msg(100.0, h), payload, r_in);
  };
  step(0);  // first use outside the window: the type supports are built once, at start
  const long n = allocations_in([&] {
    for (std::uint64_t k = 0; k < 10000; ++k) {
      step(k);
      sum += bus::from_msg(m_in).i_abc[0] + bus::from_msg(e_in).omega_m + bus::from_msg(c_in).duty[0];
    }
  });
  EXPECT_TRUE(ok);
  EXPECT_EQ(n, 0);
  EXPECT_DOUBLE_EQ(sum, 10000 * (1.0 + 120.0 + co.command.duty[0]));
  EXPECT_EQ(m_in.header().seq(), 9999u);  // the last step's message came back
}

TEST(MessagePath, TypeObjectsAreRegisteredForDiscovery) {
  // Participant's constructor registers them; a monitor with dynamic types needs them.
  bus::register_type_objects();
  auto* f = eprosima::fastrtps::types::TypeObjectFactory::get_instance();
  for (const char* name : {"drivebench::msg::Measurements", "drivebench::msg::PlantTruth", "drivebench::msg::Estimate",
                           "drivebench::msg::InverterCommand", "drivebench::msg::LoadCommand", "drivebench::msg::Reference",
                           "drivebench::msg::Status", "drivebench::msg::Telemetry"}) {
    EXPECT_NE(f->get_type_object(name, true), nullptr) << name;
  }
}

TEST(MessagePath, CoreStructsSurviveTheirMessages) {
  // `drivebench sim` hands core structs from process to process without
  // messages; this is what makes it equal to the DDS loop, which converts.
  core::PlantMeasurement pm;
  pm.i_abc = {1.25, -0.5, -0.75};
  pm.v_abc = {310.5, -155.25, -155.125};
  pm.v_dc = 559.75;
  pm.encoder_count = -123456789;
  pm.encoder_speed = -42.0625;
  pm.inverter_enabled = true;
  pm.faults = 0x5u;
  const core::PlantMeasurement pm2 = bus::from_msg(bus::to_msg(pm, bus::make_header(1, 1, 0.0)));
  EXPECT_EQ(pm2.i_abc, pm.i_abc);
  EXPECT_EQ(pm2.v_abc, pm.v_abc);
  EXPECT_EQ(pm2.v_dc, pm.v_dc);
  EXPECT_EQ(pm2.encoder_count, pm.encoder_count);
  EXPECT_EQ(pm2.encoder_speed, pm.encoder_speed);
  EXPECT_EQ(pm2.inverter_enabled, pm.inverter_enabled);
  EXPECT_EQ(pm2.faults, pm.faults);

  core::EstimatorOutput e;
  e.frequency = 23.5;
  e.omega_s = -147.65;
  e.slip = 0.031;
  e.omega_m = -70.1;
  e.i_filtered = {0.3, -1.7};
  e.dc_offset = 0.011;
  e.psi_s = {0.81, 0.12};
  e.te = 1.93;
  e.theta = -2.5;
  e.direction = -1;
  e.valid = true;
  e.rejected_samples = 7;
  const core::EstimatorOutput e2 = bus::from_msg(bus::to_msg(e, bus::make_header(1, 1, 0.0)));
  EXPECT_EQ(e2.frequency, e.frequency);
  EXPECT_EQ(e2.omega_s, e.omega_s);
  EXPECT_EQ(e2.slip, e.slip);
  EXPECT_EQ(e2.omega_m, e.omega_m);
  EXPECT_EQ(e2.i_filtered, e.i_filtered);
  EXPECT_EQ(e2.dc_offset, e.dc_offset);
  EXPECT_EQ(e2.psi_s, e.psi_s);
  EXPECT_EQ(e2.te, e.te);
  EXPECT_EQ(e2.theta, e.theta);
  EXPECT_EQ(e2.direction, e.direction);
  EXPECT_EQ(e2.valid, e.valid);
  EXPECT_EQ(e2.rejected_samples, e.rejected_samples);

  for (auto kind : {core::InverterCommand::Kind::Duty, core::InverterCommand::Kind::Switching}) {
    core::ControllerOutput c;
    c.command.enable = true;
    c.command.kind = kind;
    c.command.duty = {0.125, 0.5, 0.875};
    c.command.switches = {1, 0, 1};
    const core::InverterCommand c2 = bus::from_msg(bus::to_msg(c, core::ControllerInput{}, bus::make_header(1, 1, 0.0)));
    EXPECT_EQ(c2.enable, c.command.enable);
    EXPECT_EQ(c2.kind, c.command.kind);
    EXPECT_EQ(c2.duty, c.command.duty);
    EXPECT_EQ(c2.switches, c.command.switches);
  }
}
