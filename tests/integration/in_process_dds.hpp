#pragma once
// Helpers of the dds_tests binary, whose tests put several participants in
// one process.
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <cstring>

#include "drivebench/config/config.hpp"
#include "process.hpp"

namespace drivebench::testing {

/// The default scenario on `domain`, with the shipped QoS profiles.
inline config::ScenarioConfig in_process_scenario(int domain) {
  config::ScenarioConfig s = config::load_scenario(source("config/scenarios/vf-speed-steps.yaml"));
  s.domain = domain;
  s.qos.file = source("config/qos/drivebench.xml");
  return s;
}

/// Makes this process's participants meet as the components do, in separate
/// processes: without it Fast DDS 2.9 hands a sample to a reader of the same
/// process directly (no transport, and a content filter left to the reader).
/// Before the first participant; true when Fast DDS took the setting.
inline bool intraprocess_delivery_off() {
  constexpr const char* kXml = R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <library_settings><intraprocess_delivery>OFF</intraprocess_delivery></library_settings>
</dds>)";
  return eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->load_XML_profiles_string(kXml, std::strlen(kXml)) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

}  // namespace drivebench::testing
