// drivebench-security-probe: a participant for the DDS Security tests that
// tries to read a drive's measurements and to command its inverter, under a
// given identity or none, and reports what it achieved when stopped (SIGTERM).
//   --identity none          no security at all (an unauthenticated participant)
//   --identity NAME          certificate NAME.cert.pem ... in --security-dir
//   --component-id           take a participant id as the components do, not a tool's
//                            (the id tests: "participant: created id=N")
// Prints "participant: created|refused", "reader measurements: created|refused",
// "writer inverter_command: created|refused", "writer reference: created|refused"
// (with --try-reference), then "ready", and on SIGTERM one
// line "probe: received=N reader_matched_max=R writer_matched_max=W written=C".
// Every command it writes enables the inverter with a full duty on phase a:
// a plant that took one would leave the simulation's trajectory.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <optional>
#include <thread>

#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/participant_ids.hpp"
#include "drivebench/dds/topic_registry.hpp"

namespace db = drivebench;  // (a global ::dds from Fast DDS makes a bare dds:: ambiguous)
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  CLI::App app{"DDS Security test probe", "drivebench-security-probe"};
  int domain = 0;
  std::string drive = "drive0", identity = "none", dir, governance = "loop-sign", qos;
  bool read = false, write = false, try_reference = false, component_id = false;
  app.add_option("--domain", domain)->required();
  app.add_option("--drive", drive);
  app.add_option("--identity", identity);
  app.add_option("--security-dir", dir);
  app.add_option("--governance", governance);
  app.add_option("--qos", qos, "Fast DDS XML profiles (default: config/qos/drivebench.xml)");
  app.add_flag("--read", read, "subscribe to <drive>/measurements");
  app.add_flag("--write", write, "publish <drive>/inverter_command");
  app.add_flag("--try-reference", try_reference, "create a writer of <drive>/reference (and write nothing on it)");
  app.add_flag("--component-id", component_id, "take the lowest free participant id, as a component does");
  CLI11_PARSE(app, argc, argv);
  db::dds::install_stop_handlers();

  auto o = db::dds::tool_participant(drive + "/probe", domain, db::dds::find_qos_file(qos), identity);
  if (component_id) o.participant_id = db::dds::kComponentParticipantId;
  if (identity != "none") {
    o.security.enabled = true;
    o.security.dir = dir;
    o.security.governance = governance;
  }
  std::optional<db::dds::Participant> p;
  try {
    p.emplace(o);
  } catch (const std::exception& e) {
    std::printf("participant: refused: %s\n", e.what());
    return 3;
  }
  std::printf("participant: created id=%d\n", p->options().participant_id);
  std::optional<db::dds::Reader<db::msg::Measurements>> reader;
  std::optional<db::dds::Writer<db::msg::InverterCommand>> writer;
  if (read) {
    try {
      reader = p->reader<db::msg::Measurements>(db::dds::topic_name<db::msg::Measurements>(drive), db::dds::TopicClass::Monitor);
      std::printf("reader measurements: created\n");
    } catch (const db::dds::DdsError& e) {
      std::printf("reader measurements: refused: %s\n", e.what());
    }
  }
  if (write) {
    try {
      // The lockstep writer profile: reliable, like the controller's, so the plant's reader would take it.
      writer = p->writer<db::msg::InverterCommand>(db::dds::topic_name<db::msg::InverterCommand>(drive), db::dds::TopicClass::Loop);
      std::printf("writer inverter_command: created\n");
    } catch (const db::dds::DdsError& e) {
      std::printf("writer inverter_command: refused: %s\n", e.what());
    }
  }
  if (try_reference) {
    try {
      p->writer<db::msg::Reference>(db::dds::topic_name<db::msg::Reference>(drive), db::dds::TopicClass::Loop);
      std::printf("writer reference: created\n");
    } catch (const db::dds::DdsError& e) {
      std::printf("writer reference: refused: %s\n", e.what());
    }
  }
  std::printf("ready\n");
  std::fflush(stdout);

  std::uint64_t received = 0, written = 0, seq = 0;
  int reader_matched = 0, writer_matched = 0;
  db::msg::Measurements m;
  db::msg::InverterCommand c;
  c.enable(true);
  c.kind(0);
  c.duty({1.0, 0.0, 0.0});
  while (!db::dds::stop_requested()) {
    if (reader) {
      reader->wait(1ms);
      while (reader->take(m)) {
        ++received;
        seq = m.header().seq();
      }
      reader_matched = std::max(reader_matched, reader->matched());
    } else {
      std::this_thread::sleep_for(1ms);
    }
    if (writer) {
      c.header(db::dds::make_header(seq, seq, 0.0));
      writer->write(c);
      ++written;
      ++seq;  // no measurement to follow: guess the next steps
      writer_matched = std::max(writer_matched, writer->matched());
    }
  }
  std::printf("probe: received=%llu reader_matched_max=%d writer_matched_max=%d written=%llu\n", static_cast<unsigned long long>(received),
              reader_matched, writer_matched, static_cast<unsigned long long>(written));
  return 0;
}
