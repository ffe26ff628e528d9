// drivebench fll-bench: the synthetic frequency-step bench of thesis section
// 4.3.3 (drivebench::core::run_fll_bench). With no signal options it prints
// the three cases of Table 4.3 for SOGI-FLL and MESOGI-FLL beside the thesis
// numbers; otherwise one custom case. (No --plot: traces are not exported.)
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "drivebench/core/fll_bench.hpp"

namespace {

using drivebench::core::FllBenchConfig;
using drivebench::core::FllBenchResult;

struct Options {
  std::string estimator;  // "", "sogi" or "mesogi"
  double f0 = 50.0, f1 = 55.0, t_step = 1.0, dc = 0.0, noise = 0.0, fs = 10000.0;
  std::string harmonics;
  bool json = false;
  std::vector<CLI::Option*> signal_options;
};

std::vector<std::pair<int, double>> parse_harmonics(const std::string& text) {
  std::vector<std::pair<int, double>> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto comma = text.find(',', pos);
    const std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    const auto colon = item.find(':');
    try {
      if (colon == std::string::npos) throw std::invalid_argument("no colon");
      out.emplace_back(std::stoi(item.substr(0, colon)), std::stod(item.substr(colon + 1)));
    } catch (const std::exception&) {
      throw drivebench::cli::CommandFailure(2, "--harmonics must be ORDER:PU[,ORDER:PU...] (got '" + text + "')");
    }
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

const char* name(FllBenchConfig::Estimator e) {
  return e == FllBenchConfig::Estimator::SogiFll ? "sogi-fll" : "mesogi-fll";
}

void print_json(const char* label, FllBenchConfig::Estimator e, const FllBenchResult& r, bool last) {
  std::printf(
      "  {\"case\": \"%s\", \"estimator\": \"%s\", \"input_thd_pct\": %.6g, \"input_dc_pct\": %.6g, "
      "\"alpha_thd_pct\": %.6g, \"alpha_dc_pct\": %.6g, \"beta_thd_pct\": %.6g, \"beta_dc_pct\": %.6g, "
      "\"ripple_hz\": %.6g, \"ripple_pp_hz\": %.6g, \"mean_frequency_hz\": %.8g, \"settling_time_s\": %.6g, "
      "\"settled\": %s}%s\n",
      label, name(e), r.input_thd, r.input_dc, r.alpha_thd, r.alpha_dc, r.beta_thd, r.beta_dc, r.ripple, r.ripple_pp,
      r.mean_frequency, r.settling_time, r.settled ? "true" : "false", last ? "" : ",");
}

void print_row(const char* label, FllBenchConfig::Estimator e, const FllBenchResult& r) {
  std::printf("%-6s %-10s alpha THD %6.3f %%  DC %6.3f %% | beta THD %6.3f %%  DC %6.3f %% | ripple %.4f Hz (p-p %.4f) | "
              "settle %.3f s%s\n",
              label, name(e), r.alpha_thd, r.alpha_dc, r.beta_thd, r.beta_dc, r.ripple, r.ripple_pp, r.settling_time,
              r.settled ? "" : " (not settled)");
}

void run(const Options& o) {
  using namespace drivebench::core;
  std::vector<FllBenchConfig::Estimator> estimators;
  if (o.estimator.empty() || o.estimator == "sogi") estimators.push_back(FllBenchConfig::Estimator::SogiFll);
  if (o.estimator.empty() || o.estimator == "mesogi") estimators.push_back(FllBenchConfig::Estimator::MesogiFll);
  if (estimators.empty())
    throw drivebench::cli::CommandFailure(2, "--estimator must be sogi or mesogi (got '" + o.estimator + "')");
  bool custom = false;
  for (const auto* opt : o.signal_options) custom = custom || opt->count() > 0;

  struct Run {
    std::string label;
    FllBenchConfig::Estimator estimator;
    FllBenchResult result;
    int table_case;  // 0 for a custom run
  };
  std::vector<Run> runs;
  try {
    if (!custom) {
      for (int cs = 1; cs <= 3; ++cs)
        for (auto e : estimators) runs.push_back({"case" + std::to_string(cs), e, run_fll_bench(table43_case(cs, e)), cs});
    } else {
      for (auto e : estimators) {
        FllBenchConfig c;
        c.estimator = e;
        c.f0 = o.f0;
        c.f1 = o.f1;
        c.t_step = o.t_step;
        c.t_end = o.t_step + 1.0;
        c.dc = o.dc;
        c.noise = o.noise;
        c.fs = o.fs;
        c.harmonics = parse_harmonics(o.harmonics);
        runs.push_back({"custom", e, run_fll_bench(c), 0});
      }
    }
  } catch (const std::invalid_argument& e) {
    throw drivebench::cli::CommandFailure(2, e.what());
  }
  if (o.json) {
    std::printf("[\n");
    for (std::size_t i = 0; i < runs.size(); ++i)
      print_json(runs[i].label.c_str(), runs[i].estimator, runs[i].result, i + 1 == runs.size());
    std::printf("]\n");
    return;
  }
  for (const auto& r : runs) {
    print_row(r.label.c_str(), r.estimator, r.result);
    if (r.table_case > 0) {
      const auto t = table43_reference(r.table_case, r.estimator);
      std::printf("%-6s %-10s alpha THD %6.3f %%  DC %6.3f %% | beta THD %6.3f %%  DC %6.3f %% | ripple %.4f Hz  (thesis Table 4.3)\n",
                  "", "", t.alpha_thd, t.alpha_dc, t.beta_thd, t.beta_dc, t.ripple);
    }
  }
}

const bool registered = drivebench::cli::register_command(
    {"fll-bench", "SOGI-FLL vs MESOGI-FLL on a distorted frequency step (thesis Table 4.3)", [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       app.add_option("--estimator", opts->estimator, "sogi or mesogi (default: both)");
       opts->signal_options = {
           app.add_option("--f0", opts->f0, "frequency before the step, Hz (50)"),
           app.add_option("--f1", opts->f1, "frequency after the step, Hz (55)"),
           app.add_option("--t-step", opts->t_step, "time of the step, s (1); the run ends 1 s later"),
           app.add_option("--harmonics", opts->harmonics, "ORDER:PU list, e.g. 5:0.2,7:0.15,11:0.1"),
           app.add_option("--dc", opts->dc, "DC offset, p.u. (0)"),
           app.add_option("--noise", opts->noise, "white noise sigma, p.u. (0)"),
           app.add_option("--fs", opts->fs, "sampling rate, Hz (10000)"),
       };
       app.add_flag("--json", opts->json, "print JSON instead of a table");
       app.callback([opts] { run(*opts); });
     }});

}  // namespace
