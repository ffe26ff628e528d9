// drivebench serialises two functions of Fast DDS 2.9.1's SecurityManager
// that race (components/common/dds/src/secure_match_lock.cpp): without that,
// a participant that discovers two secured participants at the same moment
// may never authenticate one of them. Checked here: libfastrtps's calls reach
// drivebench's definitions, and secured participants started all at once, in
// rounds, every one authenticate every other. DDS domain 135.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "drivebench/dds/participant.hpp"
#include "drivebench/dds/participant_ids.hpp"
#include "drivebench/dds/secure_match_lock.hpp"
#include "drivebench/dds/topic_registry.hpp"
#include "process.hpp"

namespace db = drivebench;
using namespace drivebench::testing;

namespace {

db::dds::ParticipantOptions secured(const std::string& identity, int round) {
  auto o = db::dds::tool_participant("drive0/" + identity + "-" + std::to_string(round), 135, source("config/qos/drivebench.xml"), identity);
  o.participant_id = db::dds::kComponentParticipantId;  // the lowest usable id, as the components take
  o.security.enabled = true;
  o.security.dir = pki();
  return o;
}

}  // namespace

TEST(SecureMatchLock, LibfastrtpsCallsDrivebenchsDefinitions) {
  EXPECT_TRUE(db::dds::secure_match_lock_active());
  // The library's own functions are still there, behind drivebench's.
  for (const char* f : {"_ZN8eprosima8fastrtps4rtps8security15SecurityManager23match_builtin_endpointsERKNS1_20ParticipantProxyDataE",
                        "_ZN8eprosima8fastrtps4rtps8security15SecurityManager36match_builtin_key_exchange_endpointsERKNS1_20ParticipantProxyDataE"}) {
    void* ours = dlsym(RTLD_DEFAULT, f);
    void* theirs = dlsym(RTLD_NEXT, f);
    EXPECT_NE(ours, nullptr) << f;
    EXPECT_NE(theirs, nullptr) << f;
    EXPECT_NE(ours, theirs) << f;
  }
}

// Five identities join the domain at the same moment, four rounds. Without
// the locks about one five-process launch in eight left a pair that never
// authenticated (docs/security.md); each participant must authenticate the
// four others within 30 s, and the calls went through the locks.
TEST(SecureMatchLock, ParticipantsStartedTogetherAllAuthenticateEachOther) {
  const std::vector<std::string> ids = {"plant", "estimator", "controller", "loadgen", "logger"};
  const int n = static_cast<int>(ids.size());
  for (int round = 0; round < 4; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    const auto before = db::dds::secure_match_lock_stats();
    std::vector<std::unique_ptr<db::dds::Participant>> ps(ids.size());
    {
      std::vector<std::thread> starters;
      for (std::size_t i = 0; i < ids.size(); ++i)
        starters.emplace_back([&, i] { ps[i] = std::make_unique<db::dds::Participant>(secured(ids[i], round)); });
      for (auto& t : starters) t.join();
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    auto all_done = [&] {
      for (const auto& p : ps)
        if (p->authenticated_participants() < n - 1) return false;
      return true;
    };
    while (!all_done() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ps[i]->authenticated_participants(), n - 1) << ids[i];
    const auto after = db::dds::secure_match_lock_stats();
    // Each participant matched each other one's stateless endpoints once on
    // discovery, and its key-exchange endpoints once on authentication.
    EXPECT_GE(after.stateless_calls - before.stateless_calls, static_cast<std::uint64_t>(n * (n - 1)));
    EXPECT_GE(after.volatile_calls - before.volatile_calls, static_cast<std::uint64_t>(n * (n - 1)));
    if (HasFailure()) break;
  }
}
