#pragma once
// What the process tests of a station on a DDS domain share: loopback only (no multicast, peer
// 127.0.0.1), a domain id of the test process's own and station names that carry its pid, so
// tests running side by side do not meet; and the JSON lines of `plcrt monitor --json`.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "proc.hpp"

namespace plcrt_dds_test {

// Cyclone DDS reads its configuration from CYCLONEDDS_URI; the children inherit it.
inline void use_loopback() {
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>100</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
         "</Domain></CycloneDDS>",
         1);
}

// 1..200: within the 0..230 that DDS Security's documents can name too.
inline std::string test_domain() { return std::to_string(1 + ::getpid() % 200); }

inline std::string test_station() {
  return "t" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

// The last line of `text` that is a JSON object (an empty object when there is none, and a test
// failure that shows the text).
inline nlohmann::json last_json_line(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  nlohmann::json last;
  while (std::getline(in, line)) {
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded() && j.is_object()) last = j;
  }
  if (!last.is_object()) {
    ADD_FAILURE() << "no JSON object in the output:\n" << text;
    return nlohmann::json::object();
  }
  return last;
}

// A test with a runtime of its own: loopback, the test's domain and station name, and the
// runtime stopped at the end when the test left it running (a failed assertion).
class RuntimeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    use_loopback();
    domain_ = test_domain();
    station_ = test_station();
  }
  void TearDown() override {
    if (runtime_.pid > 0 && runtime_.code < 0) {
      kill(runtime_.pid, SIGTERM);
      runtime_.wait(std::chrono::seconds(20));
    }
  }
  std::string domain_, station_;
  plcrt_service::Proc runtime_;
};

}  // namespace plcrt_dds_test
