#pragma once

#include <cstdint>

namespace drivebench::dds {

/// Fast DDS 2.9.1 (Debian 12) races in its SecurityManager: two receive
/// threads that discover or authenticate two remote participants at once
/// share one scratch ReaderProxyData/WriterProxyData, so one of the two
/// remote participants' builtin security endpoints is never matched and the
/// authentication handshake with it never starts (eProsima fixed it after
/// 2.9.1: Fast-DDS pull request 3362). src/secure_match_lock.cpp serialises
/// the two functions that use the scratch objects, one mutex each.
struct SecureMatchLockStats {
  std::uint64_t stateless_calls = 0;  ///< SecurityManager::match_builtin_endpoints
  std::uint64_t volatile_calls = 0;   ///< SecurityManager::match_builtin_key_exchange_endpoints
};

/// True when libfastrtps's calls to both functions resolve to drivebench's
/// serialising definitions and DRIVEBENCH_SECURE_MATCH_UNLOCKED=1 did not
/// turn the locks off. Participant calls it, which also keeps the object file
/// in every link.
bool secure_match_lock_active();

/// Calls that went through the serialising definitions in this process.
SecureMatchLockStats secure_match_lock_stats();

}  // namespace drivebench::dds
