// drivebench recover FILE.h5 [--out COPY | --in-place]: makes the file of a killed writer (logger,
// sim) readable by every HDF5 tool (h5dump, h5py without swmr=True, MATLAB) without losing a row.
// It works on a copy unless asked to change the file itself (record/recovery.hpp says why).
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "drivebench/record/h5_reader.hpp"
#include "drivebench/record/recovery.hpp"

namespace drivebench::cli {
namespace {

struct RecoverOptions {
  std::string file;
  std::string out;
  bool in_place = false;
};

void recover(const RecoverOptions& o) {
  if (o.in_place && !o.out.empty()) throw CommandFailure(2, "recover: --out and --in-place exclude each other");
  const std::string target = o.in_place ? o.file : (o.out.empty() ? record::recovered_path(o.file) : o.out);
  try {
    if (o.in_place)
      record::clear_writer_flags(o.file);
    else
      record::recover_copy(o.file, target);
    const record::H5Reader r(target);
    std::printf("recover: %s -> %s (%s)\n", o.file.c_str(), target.c_str(), record::recovery_command(target).c_str());
    for (const auto& t : r.tables()) std::printf("  %-28s %10llu rows\n", t.c_str(), static_cast<unsigned long long>(r.rows(t)));
  } catch (const record::RecordError& e) {
    throw CommandFailure(1, std::string("recover: ") + e.what());
  }
}

const bool registered = register_command(
    {"recover", "make the file of a killed writer readable by every HDF5 tool (on a copy), keeping every row", [](CLI::App& app) {
       auto o = std::make_shared<RecoverOptions>();
       app.add_option("file", o->file, "run file (.h5) left by a killed logger or sim")->required();
       app.add_option("--out", o->out, "the recovered copy (default <dir>/<stem>.recovered.h5; never overwritten)");
       app.add_flag("--in-place", o->in_place, "change the file itself instead of a copy");
       app.callback([o] { recover(*o); });
     }});

}  // namespace
}  // namespace drivebench::cli
