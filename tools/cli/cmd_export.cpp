// drivebench export FILE.h5 --csv DIR [--topics a,b]: one CSV per recorded table.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "drivebench/record/export_csv.hpp"
#include "drivebench/record/h5_reader.hpp"

namespace {

struct ExportOptions {
  std::string file;
  std::string csv_dir;
  std::vector<std::string> topics;
};

const bool registered = drivebench::cli::register_command(
    {"export", "write a recorded run (HDF5) as CSV files, one per table", [](CLI::App& app) {
       auto opts = std::make_shared<ExportOptions>();
       app.add_option("file", opts->file, "recorded run (.h5)")->required();
       app.add_option("--csv", opts->csv_dir, "output directory (created if missing)")->required();
       app.add_option("--topics", opts->topics,
                      "tables to export, full path or last component (default: all)")
           ->delimiter(',');
       app.callback([opts] {
         const drivebench::record::H5Reader reader(opts->file);
         if (!reader.recovery_note().empty()) std::cerr << "note: " << reader.recovery_note() << '\n';
         for (const auto& f : drivebench::record::export_csv(reader, opts->csv_dir, opts->topics))
           std::cout << f.table << " -> " << f.path.string() << " (" << f.rows << " rows)\n";
       });
     }});

}  // namespace
