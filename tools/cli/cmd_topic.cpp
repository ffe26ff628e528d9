// drivebench topic list|echo|hz|info: looks at a running bench from outside.
// `list` and `info` only listen to DDS builtin discovery; `echo` and `hz`
// subscribe with the `monitor.reader` profile (best effort, keep-last 1), which
// matches reliable and best-effort writers alike and can never back-pressure
// the loop. Fields are printed through the run-file schema
// (record_fields/record_cells), so no command here knows a message type.
#include <algorithm>
#include <charconv>
#include <cstring>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <optional>
#include <thread>

#include "command.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/topic_registry.hpp"

namespace drivebench::cli {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// Ctrl-C ends a running echo/hz cleanly (the participant leaves the domain).
void catch_interrupt() {
  dds::install_stop_handlers();
}

struct TopicOptions {
  std::string topic;
  std::string field;
  std::string drive = "drive0";
  std::string qos;
  int domain = dds::default_domain();
  int count = 0;        ///< echo: samples to print (0 = until Ctrl-C)
  double rate = 0.0;    ///< echo: at most this many samples per second (0 = every sample taken)
  double window = 1.0;  ///< hz: s per measurement window
  int windows = 1;      ///< hz: windows to print (0 = until Ctrl-C)
  double wait = 2.0;    ///< list/info: s of discovery
  double timeout = 10.0;  ///< echo/hz: s without any sample before giving up
};

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}
std::string join(const std::set<std::string>& v, const std::string& sep) { return join(std::vector<std::string>(v.begin(), v.end()), sep); }

dds::TopicRef resolve(const TopicOptions& o) {
  auto ref = dds::resolve_loop_topic(o.topic, o.drive);
  if (!ref) {
    std::vector<std::string> known;
    for (const auto& t : dds::loop_topics()) known.push_back(t.suffix);
    throw CommandFailure(2, "unknown topic '" + o.topic + "' (loop topics: " + join(known, ", ") + "; as <suffix> or <drive>/<suffix>)");
  }
  return *ref;
}

std::size_t resolve_field(const dds::TopicRef& ref, const std::string& field) {
  if (auto i = ref.info->field_index(field)) return *i;
  std::vector<std::string> names;
  for (const auto& f : ref.info->fields) names.push_back(f.name);
  throw CommandFailure(2, "topic " + ref.full_name + " has no field '" + field + "' (fields: " + join(names, ", ") + ")");
}

/// Shortest text that reads back as the same value (doubles are shown exactly).
std::string cell_text(const record::FieldSpec& f, const record::Cell& c) {
  char buf[64];
  std::to_chars_result r{};
  switch (f.type) {
    case record::FieldType::Float64: r = std::to_chars(buf, buf + sizeof buf, c.f64); break;
    case record::FieldType::Int64: r = std::to_chars(buf, buf + sizeof buf, c.i64); break;
    case record::FieldType::UInt64:
    case record::FieldType::UInt8: r = std::to_chars(buf, buf + sizeof buf, c.u64); break;
    case record::FieldType::String: return std::string(c.bytes, strnlen(c.bytes, sizeof c.bytes));  // loop topics have none
  }
  return std::string(buf, r.ptr);
}

std::unique_ptr<dds::Participant> monitor_participant(const TopicOptions& o, const std::string& what) {
  return std::make_unique<dds::Participant>(dds::tool_participant(o.drive + "/topic-" + what, o.domain, dds::find_qos_file(o.qos), "monitor"));
}

[[noreturn]] void no_samples(const dds::TopicRef& ref, const TopicOptions& o, int matched) {
  throw CommandFailure(4, "no sample on " + ref.full_name + " within " + std::to_string(o.timeout) + " s on domain " + std::to_string(o.domain) +
                              (matched == 0 ? " (no writer matched: is a bench running there?)" : ""));
}

void list(const TopicOptions& o) {
  dds::TopicDiscovery d(o.domain);
  std::this_thread::sleep_for(std::chrono::duration<double>(o.wait));
  auto topics = d.topics();
  const std::string prefix = o.drive.empty() ? "" : o.drive + "/";
  std::erase_if(topics, [&](const auto& t) { return !prefix.empty() && t.name.rfind(prefix, 0) != 0; });
  if (topics.empty()) {
    std::printf("no topics%s discovered on domain %d within %.1f s\n", prefix.empty() ? "" : (" of " + o.drive).c_str(), o.domain, o.wait);
    return;
  }
  std::printf("%-28s %-34s %7s %7s  %-22s %s\n", "topic", "type", "writers", "readers", "writer reliability", "writer durability");
  for (const auto& t : topics)
    std::printf("%-28s %-34s %7d %7d  %-22s %s\n", t.name.c_str(), t.type_name.c_str(), t.writers, t.readers,
                t.writers ? join(t.writer_reliability, ",").c_str() : "-", t.writers ? join(t.writer_durability, ",").c_str() : "-");
}

void info(const TopicOptions& o) {
  const auto ref = resolve(o);
  std::printf("topic: %s\ntype: %s\nfields:\n", ref.full_name.c_str(), ref.info->type_name.c_str());
  for (const auto& f : ref.info->fields)
    std::printf("  %-20s %-8s %s\n", f.name.c_str(), std::string(record::to_string(f.type)).c_str(), f.unit.c_str());
  dds::TopicDiscovery d(o.domain);
  std::this_thread::sleep_for(std::chrono::duration<double>(o.wait));
  const auto topics = d.topics();
  auto it = std::find_if(topics.begin(), topics.end(), [&](const auto& t) { return t.name == ref.full_name; });
  if (it == topics.end()) {
    std::printf("on domain %d: no writer or reader seen within %.1f s\n", o.domain, o.wait);
    return;
  }
  std::printf("on domain %d: %d writer(s) [%s; %s], %d reader(s) [%s]\n", o.domain, it->writers, join(it->writer_reliability, ",").c_str(),
              join(it->writer_durability, ",").c_str(), it->readers, join(it->reader_reliability, ",").c_str());
  if (it->type_name != ref.info->type_name)
    std::printf("warning: the domain uses type %s for this topic, drivebench expects %s\n", it->type_name.c_str(), ref.info->type_name.c_str());
}

const char* severity_name(msg::Severity s) {
  switch (s) {
    case msg::Severity::INFO: return "INFO";
    case msg::Severity::WARNING: return "WARNING";
    case msg::Severity::ERROR: return "ERROR";
    case msg::Severity::FATAL: return "FATAL";
  }
  return "UNKNOWN";
}

/// `echo events`: not a loop topic (no run-file schema), so printed from the
/// typed Event. The reader uses the events profile (reliable, transient-local)
/// so a monitor started after a trip still gets the retained events; events
/// are rare and kept-last, so this reader cannot slow the loop.
void echo_events(const TopicOptions& o, const std::string& full_name) {
  static const std::vector<std::string> fields = {"node", "severity", "code", "seq", "text"};
  if (!o.field.empty() && std::find(fields.begin(), fields.end(), o.field) == fields.end())
    throw CommandFailure(2, "topic " + full_name + " has no field '" + o.field + "' (fields: " + join(fields, ", ") + ")");
  auto p = monitor_participant(o, "echo");
  auto r = p->reader<msg::Event>(full_name, dds::TopicClass::Event);
  catch_interrupt();
  int printed = 0;
  auto last_sample = Clock::now();
  msg::Event e;
  while (!dds::stop_requested() && (o.count == 0 || printed < o.count)) {
    if (!r.wait(100ms) || !r.take(e)) {
      if (Clock::now() - last_sample > std::chrono::duration<double>(o.timeout)) {
        throw CommandFailure(4, "no sample on " + full_name + " within " + std::to_string(o.timeout) + " s on domain " +
                                    std::to_string(o.domain) + (r.matched() == 0 ? " (no writer matched: is a bench running there?)" : ""));
      }
      continue;
    }
    last_sample = Clock::now();
    const std::string values[] = {e.node().to_string(), severity_name(e.severity()), std::to_string(e.code()), std::to_string(e.seq()), e.text()};
    if (!o.field.empty()) {
      const auto i = std::find(fields.begin(), fields.end(), o.field) - fields.begin();
      std::printf("%s\n", values[i].c_str());
    } else {
      for (std::size_t i = 0; i < fields.size(); ++i) std::printf("%s: %s\n", fields[i].c_str(), values[i].c_str());
      std::printf("---\n");
    }
    std::fflush(stdout);
    ++printed;
  }
}

void echo(const TopicOptions& o) {
  // events: the suffix alone or <drive>/events.
  if (o.topic == "events" || (o.topic.size() > 7 && o.topic.compare(o.topic.size() - 7, 7, "/events") == 0)) {
    echo_events(o, o.topic == "events" ? o.drive + "/events" : o.topic);
    return;
  }
  // Monitor topics (telemetry) print like loop topics, from their own field list.
  const auto mref = dds::resolve_monitor_topic(o.topic, o.drive);
  const auto ref = mref ? dds::TopicRef{nullptr, mref->drive, mref->full_name} : resolve(o);
  const auto& fields = mref ? mref->info->fields : ref.info->fields;
  std::optional<std::size_t> field;
  if (!o.field.empty()) {
    if (mref) {
      field = mref->info->field_index(o.field);
      if (!field) {
        std::vector<std::string> names;
        for (const auto& f : fields) names.push_back(f.name);
        throw CommandFailure(2, "topic " + ref.full_name + " has no field '" + o.field + "' (fields: " + join(names, ", ") + ")");
      }
    } else {
      field = resolve_field(ref, o.field);
    }
  }
  auto p = monitor_participant(o, "echo");
  auto r = mref ? dds::make_monitor_cell_reader(*p, *mref) : dds::make_cell_reader(*p, ref.info->id, ref.full_name, dds::TopicClass::Monitor);
  catch_interrupt();
  std::vector<record::Cell> row, newest;
  int printed = 0;
  auto last_sample = Clock::now();
  std::optional<Clock::time_point> last_print;
  const auto min_gap = o.rate > 0 ? std::chrono::duration<double>(1.0 / o.rate) : std::chrono::duration<double>(0);
  while (!dds::stop_requested() && (o.count == 0 || printed < o.count)) {
    bool got = false;
    if (r->wait(100ms))
      while (r->take(row)) {
        got = true;
        newest.swap(row);
        if (o.rate <= 0) break;  // print every sample taken; rate-limited: keep only the newest
      }
    const auto now = Clock::now();
    if (!got) {
      if (now - last_sample > std::chrono::duration<double>(o.timeout)) no_samples(ref, o, r->matched());
      continue;
    }
    last_sample = now;
    if (last_print && now - *last_print < min_gap) continue;
    last_print = now;
    if (field) {
      std::printf("%s\n", cell_text(fields[*field], newest[*field]).c_str());
    } else {
      for (std::size_t i = 0; i < newest.size(); ++i)
        std::printf("%s: %s\n", fields[i].name.c_str(), cell_text(fields[i], newest[i]).c_str());
      std::printf("---\n");
    }
    std::fflush(stdout);
    ++printed;
  }
}

void hz(const TopicOptions& o) {
  const auto ref = resolve(o);
  if (o.window <= 0) throw CommandFailure(2, "--window must be > 0 s");
  auto p = monitor_participant(o, "hz");
  auto r = dds::make_cell_reader(*p, ref.info->id, ref.full_name, dds::TopicClass::Monitor);
  const std::size_t seq_i = *ref.info->field_index("seq"), time_i = *ref.info->field_index("sim_time");
  catch_interrupt();
  std::vector<record::Cell> row;
  // The rate comes from the publisher's seq numbers, not from the samples this
  // best-effort keep-last-1 monitor happened to take, so a slow monitor still
  // reports the writer's rate (and says how many samples it saw).
  struct Mark { Clock::time_point wall; std::uint64_t seq; double sim; };
  std::optional<Mark> first;
  std::uint64_t received = 0;
  int done = 0;
  auto last_sample = Clock::now();
  while (!dds::stop_requested() && (o.windows == 0 || done < o.windows)) {
    if (!r->wait(50ms)) {
      if (Clock::now() - last_sample > std::chrono::duration<double>(o.timeout)) no_samples(ref, o, r->matched());
      continue;
    }
    while (r->take(row)) {
      const auto now = Clock::now();
      last_sample = now;
      const Mark m{now, row[seq_i].u64, row[time_i].f64};
      if (!first) {
        first = m;
        received = 0;
        continue;
      }
      ++received;
      const double wall = std::chrono::duration<double>(m.wall - first->wall).count();
      if (wall < o.window) continue;
      const double steps = static_cast<double>(m.seq - first->seq);
      std::printf("%s: rate %.1f Hz over %.3f s (seq %llu..%llu, this monitor took %llu samples; sim time ran at %.3fx wall time)\n",
                  ref.full_name.c_str(), steps / wall, wall, static_cast<unsigned long long>(first->seq), static_cast<unsigned long long>(m.seq),
                  static_cast<unsigned long long>(received), (m.sim - first->sim) / wall);
      std::fflush(stdout);
      ++done;
      first = m;
      received = 0;
      break;
    }
  }
}

const bool registered = register_command(
    {"topic", "inspect the topics of a running bench: list, echo, hz, info", [](CLI::App& app) {
       auto o = std::make_shared<TopicOptions>();
       app.require_subcommand(1);
       auto common = [o](CLI::App* sub) {
         sub->add_option("--domain", o->domain, "DDS domain (default $DRIVEBENCH_DOMAIN or 0)");
         sub->add_option("--drive", o->drive, "drive instance for topic suffixes (default drive0)");
         sub->add_option("--qos", o->qos, "QoS profile file (default config/qos/drivebench.xml)");
       };
       auto* l = app.add_subcommand("list", "topics discovered on the domain with their types, endpoints and writer QoS");
       common(l);
       l->add_option("--wait", o->wait, "s of discovery before printing");
       l->callback([o] { list(*o); });

       auto* i = app.add_subcommand("info", "a loop topic's type and fields, and who writes and reads it");
       common(i);
       i->add_option("topic", o->topic, "topic: suffix (estimate) or full name (drive0/estimate)")->required();
       i->add_option("--wait", o->wait, "s of discovery");
       i->callback([o] { info(*o); });

       auto* e = app.add_subcommand("echo", "prints samples of a loop topic, of telemetry or of events, every field by name or one field");
       common(e);
       e->add_option("topic", o->topic, "topic: suffix (estimate, events) or full name (drive0/estimate)")->required();
       e->add_option("--field", o->field, "print only this field's value, one per line");
       e->add_option("--count", o->count, "samples to print (default: until Ctrl-C)")->check(CLI::NonNegativeNumber);
       e->add_option("--rate", o->rate, "print at most this many samples per second")->check(CLI::NonNegativeNumber);
       e->add_option("--timeout", o->timeout, "s without samples before failing (exit 4)");
       e->callback([o] { echo(*o); });

       auto* h = app.add_subcommand("hz", "the publication rate of a loop topic (from its seq numbers)");
       common(h);
       h->add_option("topic", o->topic, "topic: suffix (estimate) or full name (drive0/estimate)")->required();
       h->add_option("--window", o->window, "s per measurement window");
       h->add_option("--windows", o->windows, "windows to print (0: until Ctrl-C)")->check(CLI::NonNegativeNumber);
       h->add_option("--timeout", o->timeout, "s without samples before failing (exit 4)");
       h->callback([o] { hz(*o); });
     }});

}  // namespace
}  // namespace drivebench::cli
