#include "drivebench/core/csv_table.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

namespace drivebench::core {

namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split(std::string_view line, char sep) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const auto pos = line.find(sep, start);
    cells.push_back(trim(line.substr(start, pos == std::string_view::npos ? std::string_view::npos : pos - start)));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return cells;
}

bool is_time_column(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower == "t" || lower == "time" || lower.rfind("t_", 0) == 0 || lower.rfind("time_", 0) == 0;
}

}  // namespace

CsvError::CsvError(std::string src, std::size_t ln, const std::string& reason)
    : std::runtime_error(src + ":" + (ln ? std::to_string(ln) + ": " : std::string(" ")) + reason),
      source(std::move(src)),
      line(ln) {}

std::size_t CsvTable::column_index(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw std::out_of_range("no column named '" + std::string(name) + "'");
}

std::vector<double> CsvTable::column(std::string_view name) const {
  const auto j = column_index(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r[j]);
  return out;
}

CsvTable parse_csv_table(std::string_view text, std::string_view source_name, std::vector<std::string> required_columns) {
  const std::string source(source_name);
  CsvTable table;
  char sep = ',';
  bool have_header = false;
  std::size_t time_col = std::string_view::npos;
  std::size_t header_line = 0;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto eol = text.find('\n', pos);
    const auto raw = text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos);
    pos = eol == std::string_view::npos ? text.size() + 1 : eol + 1;
    ++line_no;
    auto line = trim(raw);
    if (line_no == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line = trim(line.substr(3));  // UTF-8 BOM from spreadsheets
    if (line.empty() || line.front() == '#') continue;

    if (!have_header) {
      // The separator is whichever of , ; TAB occurs in the header (comma wins).
      if (line.find(',') == std::string_view::npos) {
        if (line.find(';') != std::string_view::npos) sep = ';';
        else if (line.find('\t') != std::string_view::npos) sep = '\t';
      }
      for (auto c : split(line, sep)) {
        if (c.empty()) throw CsvError(source, line_no, "empty column name in header");
        if (std::find(table.columns.begin(), table.columns.end(), c) != table.columns.end())
          throw CsvError(source, line_no, "duplicate column '" + std::string(c) + "'");
        table.columns.emplace_back(c);
      }
      for (const auto& req : required_columns) {
        if (std::find(table.columns.begin(), table.columns.end(), req) == table.columns.end())
          throw CsvError(source, line_no, "missing required column '" + req + "'");
      }
      for (std::size_t j = 0; j < table.columns.size(); ++j) {
        if (is_time_column(table.columns[j])) {
          time_col = j;
          break;
        }
      }
      have_header = true;
      header_line = line_no;
      continue;
    }

    const auto cells = split(line, sep);
    if (cells.size() != table.columns.size())
      throw CsvError(source, line_no,
                     "expected " + std::to_string(table.columns.size()) + " cells, got " + std::to_string(cells.size()));
    std::vector<double> row;
    row.reserve(cells.size());
    for (std::size_t j = 0; j < cells.size(); ++j) {
      double v = 0.0;
      const auto* b = cells[j].data();
      const auto* e = b + cells[j].size();
      if (!cells[j].empty() && *b == '+') ++b;  // from_chars rejects a leading '+'
      const auto [ptr, ec] = std::from_chars(b, e, v);
      if (cells[j].empty() || ec != std::errc() || ptr != e || !std::isfinite(v))
        throw CsvError(source, line_no,
                       "non-numeric cell '" + std::string(cells[j]) + "' in column '" + table.columns[j] + "'");
      row.push_back(v);
    }
    if (time_col != std::string_view::npos && !table.rows.empty() && !(row[time_col] > table.rows.back()[time_col]))
      throw CsvError(source, line_no,
                     "non-monotonic time in column '" + table.columns[time_col] + "' (" + std::to_string(row[time_col]) +
                         " after " + std::to_string(table.rows.back()[time_col]) + ")");
    table.rows.push_back(std::move(row));
  }
  if (!have_header) throw CsvError(source, 0, "empty file (no header line)");
  if (table.rows.empty()) throw CsvError(source, header_line, "no data rows after the header");
  return table;
}

}  // namespace drivebench::core
