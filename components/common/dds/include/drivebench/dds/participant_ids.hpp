#pragma once
// Which RTPS participant id a participant of this host takes. The id fixes
// its ports: UDP ports and the shared-memory ports /dev/shm/fastrtps_port<N>.
//
// Fast DDS 2.9.1 picks the lowest id whose UDP port is free. A SIGKILLed
// participant frees its UDP ports but leaves its shared-memory ports behind
// as zombies, and its live peers keep them mapped: a participant that takes
// the same id re-creates the port, and what the peers write lands in the
// segment they still hold (docs/faults.md, "Reused participant ids"). So a
// participant takes an id whose UDP ports are free and whose ports are not
// zombies that a process maps: a component the lowest, a tool the next from
// a counter.
#include <fastdds/rtps/common/PortParameters.h>

#include <cstdint>
#include <string>

namespace drivebench::dds {

/// The ids each kind of participant takes: components from 0 up, tools the 50 after.
struct ParticipantIdRange {
  int first, count;
};
inline constexpr ParticipantIdRange kComponentParticipantIds{0, 60};
inline constexpr ParticipantIdRange kToolParticipantIds{60, 50};
/// ParticipantOptions::participant_id values that ask for a choice (Participant's constructor).
inline constexpr int kComponentParticipantId = -1;  ///< the lowest usable in kComponentParticipantIds
inline constexpr int kToolParticipantId = -2;       ///< the next usable tool id after next_tool_participant_id()

/// The two unicast ports that participant `id` on `domain` listens on
/// (Fast DDS's well-known port formula with `ports`' gains and offsets).
struct ParticipantPorts {
  std::uint32_t metatraffic, user;
};
ParticipantPorts participant_ports(const eprosima::fastrtps::rtps::PortParameters& ports, int domain, int id);
/// The file of shared-memory port `port`: /dev/shm/fastrtps_port<port>.
std::string shared_memory_port_file(std::uint32_t port);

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

/// The first usable id of `range` on `domain`, counting from `start` (and
/// round): its metatraffic and user unicast ports (from `ports`) are free over
/// UDP, no live process holds one of them over shared memory (its "_el" lock
/// file there and locked), and no process maps (/proc/<pid>/maps) one of them
/// that is a zombie (its "_el" lock file there and not locked). -1 when there
/// is none (Fast DDS then chooses).
/// Call it under a ParticipantIdLock.
int free_participant_id(const eprosima::fastrtps::rtps::PortParameters& ports, int domain, ParticipantIdRange range, int start);

/// Where the next tool of this host starts looking: 60-109, one after the
/// other (a counter in kToolParticipantIdCounter), so that consecutive tools
/// take consecutive ids.
int next_tool_participant_id();
/// The counter's file: the number of tools started so far, a native uint32_t.
inline constexpr char kToolParticipantIdCounter[] = "/dev/shm/drivebench-tool-participant-ids";

}  // namespace drivebench::dds
