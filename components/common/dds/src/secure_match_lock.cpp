// Fast DDS 2.9.1's SecurityManager (the Debian 12 package) builds the proxy
// of each remote participant's builtin security endpoints in one member
// object per kind (temp_stateless_*_proxy_data_, temp_volatile_*_proxy_data_)
// without a lock. A participant receives discovery data on several threads
// (UDP multicast, UDP unicast, shared memory), so when two remote participants
// are discovered at the same moment one thread can overwrite the GUID the
// other is about to match: the other participant's stateless reader is then
// never matched, every authentication request to it goes nowhere, and the
// pair never authenticates (both sides silent, no error). Seen in about one
// secured five-process launch in eight on the 2-core VM; docs/security.md.
//
// The executable's definitions of the two member functions win the symbol
// lookup over libfastrtps's own (its calls go through the PLT), so libfastrtps
// calls these, which take a mutex and call the library's function. Two
// mutexes, not one: a thread that holds the stateless reader's mutex can
// reach the key-exchange function (Fast DDS had that deadlock with one lock,
// pull request 702). DRIVEBENCH_SECURE_MATCH_UNLOCKED=1 calls straight
// through, for A/B runs with the same build.

#include "drivebench/dds/secure_match_lock.hpp"

#include <dlfcn.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string_view>

// Itanium ABI: a non-virtual member function is a function whose first
// argument is `this`. Neither class is in Fast DDS's installed headers.
#define DRIVEBENCH_SM_MATCH "_ZN8eprosima8fastrtps4rtps8security15SecurityManager23match_builtin_endpointsERKNS1_20ParticipantProxyDataE"
#define DRIVEBENCH_SM_KEY_EXCHANGE \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager36match_builtin_key_exchange_endpointsERKNS1_20ParticipantProxyDataE"

namespace {

using MatchFn = void (*)(void* security_manager, const void* participant_proxy_data);

struct Serialised {
  explicit Serialised(const char* name) : symbol(name) {}
  const char* symbol;
  std::mutex mutex;
  std::atomic<MatchFn> next{nullptr};
  std::atomic<std::uint64_t> calls{0};

  void call(void* self, const void* data) {
    MatchFn f = next.load(std::memory_order_acquire);
    if (f == nullptr) {
      f = reinterpret_cast<MatchFn>(dlsym(RTLD_NEXT, symbol));
      // Only libfastrtps calls this symbol, so it is there.
      if (f == nullptr) {
        std::fprintf(stderr, "drivebench: %s not found after drivebench's definition (dlsym: %s)\n", symbol, dlerror());
        std::abort();
      }
      next.store(f, std::memory_order_release);
    }
    calls.fetch_add(1, std::memory_order_relaxed);
    if (unlocked) return f(self, data);
    std::lock_guard lock(mutex);
    f(self, data);
  }
  static bool unlocked;
};

bool Serialised::unlocked = [] {
  const char* v = std::getenv("DRIVEBENCH_SECURE_MATCH_UNLOCKED");
  return v != nullptr && std::string_view(v) == "1";
}();

Serialised stateless_match{DRIVEBENCH_SM_MATCH};
Serialised volatile_match{DRIVEBENCH_SM_KEY_EXCHANGE};

}  // namespace

extern "C" void drivebench_sm_match_builtin_endpoints(void* self, const void* data) __asm__(DRIVEBENCH_SM_MATCH);
extern "C" void drivebench_sm_match_builtin_endpoints(void* self, const void* data) { stateless_match.call(self, data); }

extern "C" void drivebench_sm_match_key_exchange(void* self, const void* data) __asm__(DRIVEBENCH_SM_KEY_EXCHANGE);
extern "C" void drivebench_sm_match_key_exchange(void* self, const void* data) { volatile_match.call(self, data); }

namespace drivebench::dds {

bool secure_match_lock_active() {
  return !Serialised::unlocked &&
         dlsym(RTLD_DEFAULT, DRIVEBENCH_SM_MATCH) == reinterpret_cast<void*>(&drivebench_sm_match_builtin_endpoints) &&
         dlsym(RTLD_DEFAULT, DRIVEBENCH_SM_KEY_EXCHANGE) == reinterpret_cast<void*>(&drivebench_sm_match_key_exchange);
}

SecureMatchLockStats secure_match_lock_stats() {
  return {stateless_match.calls.load(std::memory_order_relaxed), volatile_match.calls.load(std::memory_order_relaxed)};
}

}  // namespace drivebench::dds
