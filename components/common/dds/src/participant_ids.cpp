#include "drivebench/dds/participant_ids.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

namespace drivebench::dds {

namespace {

bool udp_port_free(std::uint32_t port) {
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (s < 0) return true;  // cannot tell: let Fast DDS find out
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool free = ::bind(s, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  ::close(s);
  return free;
}

bool shm_port_left_behind(std::uint32_t port) {
  std::error_code ec;
  return std::filesystem::exists("/dev/shm/fastrtps_port" + std::to_string(port), ec);
}

}  // namespace

ParticipantIdLock::ParticipantIdLock() {
  fd_ = ::open("/dev/shm/drivebench-participant-ids.lock", O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ >= 0 && ::flock(fd_, LOCK_EX) != 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

ParticipantIdLock::~ParticipantIdLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

int free_component_participant_id(const eprosima::fastrtps::rtps::PortParameters& ports, int domain) {
  const std::uint32_t base = ports.portBase + ports.domainIDGain * static_cast<std::uint32_t>(domain);
  for (int id = 0; id < kFirstToolParticipantId; ++id) {
    const std::uint32_t step = ports.participantIDGain * static_cast<std::uint32_t>(id);
    const std::uint32_t meta = base + ports.offsetd1 + step, user = base + ports.offsetd3 + step;
    if (meta > 65535 || user > 65535) break;
    if (shm_port_left_behind(meta) || shm_port_left_behind(user)) continue;
    if (udp_port_free(meta) && udp_port_free(user)) return id;
  }
  return -1;
}

int next_tool_participant_id() {
  // Consecutive tools of this host take consecutive ids from a counter in
  // /dev/shm: an id comes back only after 50 tools. (Spreading by pid, as
  // before, repeated an id every second or third tool: each tool process uses
  // about 20 pids for its threads.)
  const int fd = ::open("/dev/shm/drivebench-tool-participant-ids", O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return kFirstToolParticipantId + static_cast<int>(getpid() % kToolParticipantIds);
  std::uint32_t n = 0;
  if (::flock(fd, LOCK_EX) == 0) {
    if (::pread(fd, &n, sizeof n, 0) != static_cast<ssize_t>(sizeof n)) n = static_cast<std::uint32_t>(getpid());
    const std::uint32_t next = n + 1;
    if (::pwrite(fd, &next, sizeof next, 0) != static_cast<ssize_t>(sizeof next)) n = static_cast<std::uint32_t>(getpid());
    ::flock(fd, LOCK_UN);
  } else {
    n = static_cast<std::uint32_t>(getpid());
  }
  ::close(fd);
  return kFirstToolParticipantId + static_cast<int>(n % kToolParticipantIds);
}

}  // namespace drivebench::dds
