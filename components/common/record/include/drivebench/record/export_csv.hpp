#pragma once
// CSV export of a recorded run: one file per table, header = field names, one line per row.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "drivebench/record/h5_reader.hpp"

namespace drivebench::record {

struct CsvFile {
  std::string table;
  std::filesystem::path path;
  std::uint64_t rows = 0;
};

/// Resolves table selectors: an exact table path, or its last component when that is unique
/// ("measurements" for "drive0/measurements"). Empty selectors = all tables. Throws RecordError
/// naming an unknown or ambiguous selector and listing the tables.
std::vector<std::string> select_tables(const H5Reader& reader,
                                       const std::vector<std::string>& selectors);

/// Writes <dir>/<table with '/' -> '.'>.csv for every selected table (dir is created).
/// Doubles are written in shortest round-trip form (std::to_chars), so values survive exactly.
/// Reads the file in blocks, so big runs do not need to fit in memory.
std::vector<CsvFile> export_csv(const H5Reader& reader, const std::filesystem::path& dir,
                                const std::vector<std::string>& tables = {});

}  // namespace drivebench::record
