#include "bench_hops.hpp"

#include <algorithm>
#include <cstdint>
#include <map>

#include "bench_pingpong.hpp"
#include "drivebench/record/h5_reader.hpp"

namespace drivebench::cli {

namespace {
/// Publish time by seq (-1: no sample of that step).
using Stamps = std::vector<std::int64_t>;

Stamps stamps(const record::H5Reader& r, const std::string& table) {
  const auto tables = r.tables();
  if (std::find(tables.begin(), tables.end(), table) == tables.end()) return {};
  const auto seq = r.read_u64(table, "seq");
  const auto t = r.read_i64(table, "publish_time_ns");
  Stamps out;
  for (std::size_t i = 0; i < seq.size() && i < t.size(); ++i) {
    if (seq[i] >= out.size()) out.resize(seq[i] + 1, -1);
    out[seq[i]] = t[i];
  }
  return out;
}
}  // namespace

std::vector<HopStats> lockstep_hops(const std::string& run_file) {
  record::H5Reader r(run_file);
  const auto tables = r.tables();
  const std::string drive = tables.empty() ? std::string() : tables.front().substr(0, tables.front().find('/'));
  std::map<std::string, Stamps> t;
  for (const char* topic : {"measurements", "estimate", "inverter_command", "load_command", "reference"}) t[topic] = stamps(r, drive + "/" + topic);
  struct Hop {
    const char* name;
    const char* path;
    const char* from;
    int from_offset;  ///< the sample of step k + from_offset ...
    const char* to;
    int to_offset;    ///< ... feeds the sample of step k + to_offset
  };
  // The lockstep order (README "Timing modes"): measurement k feeds estimate,
  // reference, load command and inverter command k; the controller also
  // waits for estimate and reference k-1; the plant publishes measurement k+1
  // once inverter command k (and load command k-1) arrived.
  const Hop hops[] = {
      {"measurement_to_estimate", "plant -> estimator (+ estimator step)", "measurements", 0, "estimate", 0},
      {"measurement_to_load_command", "plant -> load generator (+ player step)", "measurements", 0, "load_command", 0},
      {"measurement_to_command", "plant -> controller (+ controller step)", "measurements", 0, "inverter_command", 0},
      {"estimate_to_command", "estimate k-1 -> controller's command k", "estimate", 0, "inverter_command", 1},
      {"reference_to_command", "reference k-1 -> controller's command k", "reference", 0, "inverter_command", 1},
      {"command_to_measurement", "controller -> plant (+ plant step)", "inverter_command", 0, "measurements", 1},
      {"step", "measurement k -> measurement k+1", "measurements", 0, "measurements", 1},
  };
  std::vector<HopStats> out;
  for (const auto& h : hops) {
    const auto& a = t[h.from];
    const auto& b = t[h.to];
    std::vector<double> d;
    for (std::size_t k = 0; k + static_cast<std::size_t>(h.to_offset) < b.size() && k < a.size(); ++k) {
      const auto ta = a[k + static_cast<std::size_t>(h.from_offset)];
      const auto tb = b[k + static_cast<std::size_t>(h.to_offset)];
      if (ta >= 0 && tb >= 0) d.push_back(static_cast<double>(tb - ta) * 1e-3);
    }
    HopStats s;
    s.name = h.name;
    s.path = h.path;
    s.samples = d.size();
    s.p50_us = percentile(d, 0.50);
    s.p99_us = percentile(d, 0.99);
    s.max_us = d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
    out.push_back(s);
  }
  return out;
}

}  // namespace drivebench::cli
