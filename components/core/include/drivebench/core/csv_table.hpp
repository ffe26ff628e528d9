#pragma once
// A numeric table parsed from CSV text already in memory (core does no file
// I/O: the config layer reads the file and hands the text over). Used for
// custom drive cycles, load tables and road-grade tables.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace drivebench::core {

/// Thrown for malformed CSV; what() reads "SOURCE:LINE: reason".
struct CsvError : std::runtime_error {
  CsvError(std::string source, std::size_t line, const std::string& reason);
  std::string source;
  std::size_t line;  ///< 1-based line in the text (0 when the problem is not tied to a line)
};

struct CsvTable {
  std::vector<std::string> columns;          ///< header names, trimmed
  std::vector<std::vector<double>> rows;     ///< rows[i][j] = value of column j in data row i

  /// Index of a column by name (exact, case-sensitive); throws std::out_of_range if absent.
  std::size_t column_index(std::string_view name) const;
  /// All values of one column, in row order.
  std::vector<double> column(std::string_view name) const;
};

/// Parses comma-separated text (';' and tabs are also accepted as separators,
/// decided from the header line). Lines that are empty or start with '#' are
/// skipped. The first other line is the header. Every cell must be a finite
/// number. If the table has a column named "t", "time", or starting with
/// "t_" / "time_" (e.g. "time_s"), its values must be strictly increasing.
/// `required_columns` must all be present in the header.
/// Throws CsvError naming `source_name`, the line and the reason.
CsvTable parse_csv_table(std::string_view text, std::string_view source_name,
                         std::vector<std::string> required_columns = {});

}  // namespace drivebench::core
