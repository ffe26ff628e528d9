#pragma once
// Which RTPS participant id a participant of this host takes. The id fixes
// its ports: UDP ports and the shared-memory ports /dev/shm/fastrtps_port<N>.
//
// Fast DDS 2.9.1 picks the lowest id whose UDP port is free. A SIGKILLed
// participant frees its UDP ports but leaves its shared-memory port files
// behind, and its live peers keep that port open: a participant that takes
// the same id re-creates the port, and what the peers write lands in the
// segment they still hold (docs/faults.md, "Reused participant ids"). So
// the components take the lowest id whose UDP ports are free *and* whose
// port files do not exist, and tools count through ids of their own.
#include <fastdds/rtps/common/PortParameters.h>

namespace drivebench::dds {

/// Components take ids below kFirstToolParticipantId; tools take the next kToolParticipantIds.
inline constexpr int kFirstToolParticipantId = 60;
inline constexpr int kToolParticipantIds = 50;

/// The host-wide lock (a flock on /dev/shm/drivebench-participant-ids.lock)
/// held from choosing a component's id until its participant has made its
/// ports, so that two components starting together do not both see one id as
/// free. Without /dev/shm it holds nothing.
class ParticipantIdLock {
 public:
  ParticipantIdLock();
  ~ParticipantIdLock();
  ParticipantIdLock(const ParticipantIdLock&) = delete;
  ParticipantIdLock& operator=(const ParticipantIdLock&) = delete;

 private:
  int fd_ = -1;
};

/// The lowest id in [0, kFirstToolParticipantId) on `domain` whose metatraffic
/// and user unicast ports (from `ports`) are free over UDP and have no
/// shared-memory port file; -1 when there is none (Fast DDS then chooses).
/// Call it under a ParticipantIdLock.
int free_component_participant_id(const eprosima::fastrtps::rtps::PortParameters& ports, int domain);

/// The participant id of the next tool on this host: 60-109, one after the
/// other (a counter in /dev/shm), so that a tool does not take the id of one
/// that just left. dds::tool_participant() uses it.
int next_tool_participant_id();

}  // namespace drivebench::dds
