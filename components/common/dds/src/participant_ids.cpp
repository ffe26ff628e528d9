#include "drivebench/dds/participant_ids.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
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

const std::string kPortFile = "/dev/shm/fastrtps_port";

// Fast DDS's own test (SharedMemGlobal::Port::is_zombie): a port's owner
// holds an flock on its "_el" file while it lives and removes the file when it
// closes, so a file that is there and not locked is a dead owner's.
enum class PortOwner { None, Live, Dead };
PortOwner shared_memory_port_owner(std::uint32_t port) {
  const int fd = ::open((shared_memory_port_file(port) + "_el").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return PortOwner::None;
  const bool unlocked = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);  // releases the probe's lock; the file stays for Fast DDS
  return unlocked ? PortOwner::Dead : PortOwner::Live;
}

// The shared-memory ports that some process of this host has mapped, from
// /proc/<pid>/maps. A map this process may not read (another user's process,
// or a container's init) is skipped: the port files are created 0644, so
// another user's participant could not have opened this user's ports.
std::set<std::uint32_t> mapped_ports() {
  std::set<std::uint32_t> ports;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string pid = entry.path().filename().string();
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    std::ifstream maps(entry.path() / "maps");
    for (std::string line; std::getline(maps, line);) {
      const auto at = line.find(kPortFile);
      // A "(deleted)" mapping is of an older segment that was replaced, not of the file there now.
      if (at == std::string::npos || line.find(" (deleted)", at) != std::string::npos) continue;
      const auto digits = line.c_str() + at + kPortFile.size();
      char* end = nullptr;
      const unsigned long port = std::strtoul(digits, &end, 10);
      if (end != digits && *end == '\0') ports.insert(static_cast<std::uint32_t>(port));
    }
  }
  return ports;
}

}  // namespace

ParticipantPorts participant_ports(const eprosima::fastrtps::rtps::PortParameters& ports, int domain, int id) {
  const std::uint32_t base = ports.portBase + ports.domainIDGain * static_cast<std::uint32_t>(domain) +
                             ports.participantIDGain * static_cast<std::uint32_t>(id);
  return {base + ports.offsetd1, base + ports.offsetd3};
}

std::string shared_memory_port_file(std::uint32_t port) { return kPortFile + std::to_string(port); }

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

int free_participant_id(const eprosima::fastrtps::rtps::PortParameters& ports, int domain, ParticipantIdRange range, int start) {
  std::optional<std::set<std::uint32_t>> mapped;  // read once, when a zombie port is found
  for (int i = 0; i < range.count; ++i) {
    const int id = range.first + (start - range.first + i) % range.count;
    const auto [meta, user] = participant_ports(ports, domain, id);
    if (meta > 65535 || user > 65535) continue;
    if (!udp_port_free(meta) || !udp_port_free(user)) continue;  // a live participant's
    // A live participant without UDP (a profile with shared memory only) holds
    // only its port locks; two in one process with one id break Fast DDS's
    // bookkeeping (the second's failed creation took the first one down).
    const PortOwner m = shared_memory_port_owner(meta), u = shared_memory_port_owner(user);
    if (m == PortOwner::Live || u == PortOwner::Live) continue;
    if (m == PortOwner::Dead || u == PortOwner::Dead) {
      // A killed participant's: Fast DDS would re-create the port under the
      // peers that still map it. Reusable once no process maps it.
      if (!mapped) mapped = mapped_ports();
      if (mapped->count(meta) || mapped->count(user)) continue;
    }
    return id;
  }
  return -1;
}

int next_tool_participant_id() {
  // Spreading by pid, as before, repeated an id every second or third tool:
  // each tool process uses about 20 pids for its threads.
  const int fd = ::open(kToolParticipantIdCounter, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  const auto [first, count] = kToolParticipantIds;
  if (fd < 0) return first + static_cast<int>(getpid() % count);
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
  return first + static_cast<int>(n % count);
}

}  // namespace drivebench::dds
