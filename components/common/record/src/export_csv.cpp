#include "drivebench/record/export_csv.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <system_error>

namespace drivebench::record {

namespace {

std::string list(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "none" : out;
}

// RFC 4180 quoting, only when needed (field names are normally plain identifiers).
std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

template <class T>
void append_number(std::string& line, T value) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  line.append(buf, r.ptr);
}

}  // namespace

std::vector<std::string> select_tables(const H5Reader& reader,
                                       const std::vector<std::string>& selectors) {
  const auto all = reader.tables();
  if (selectors.empty()) return all;
  std::vector<std::string> chosen;
  for (const auto& sel : selectors) {
    std::vector<std::string> hits;
    for (const auto& t : all)
      if (t == sel) hits = {t};
    if (hits.empty())
      for (const auto& t : all) {
        const auto slash = t.rfind('/');
        if (slash != std::string::npos && t.compare(slash + 1, std::string::npos, sel) == 0)
          hits.push_back(t);
      }
    if (hits.empty())
      throw RecordError(reader.path() + ": no table '" + sel + "' (tables: " + list(all) + ")");
    if (hits.size() > 1)
      throw RecordError(reader.path() + ": table '" + sel + "' is ambiguous (" + list(hits) +
                        "); give the full path");
    if (std::find(chosen.begin(), chosen.end(), hits.front()) == chosen.end())
      chosen.push_back(hits.front());
  }
  return chosen;
}

std::vector<CsvFile> export_csv(const H5Reader& reader, const std::filesystem::path& dir,
                                const std::vector<std::string>& tables) {
  const auto chosen = select_tables(reader, tables);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw RecordError("export_csv: cannot create " + dir.string() + ": " + ec.message());

  constexpr std::uint64_t kBlock = 65536;  // rows read per column at a time
  std::vector<CsvFile> out;
  for (const auto& table : chosen) {
    std::string name = table;
    for (char& c : name)
      if (c == '/') c = '.';
    CsvFile result{table, dir / (name + ".csv"), reader.rows(table)};
    std::ofstream csv(result.path, std::ios::binary | std::ios::trunc);
    if (!csv) throw RecordError("export_csv: cannot write " + result.path.string());

    const auto fields = reader.fields(table);
    std::string line;
    for (std::size_t f = 0; f < fields.size(); ++f) {
      if (f) line += ',';
      line += csv_quote(fields[f].name);
    }
    csv << line << '\n';

    struct Column {
      std::vector<double> f64;
      std::vector<std::int64_t> i64;
      std::vector<std::uint64_t> u64;
      std::vector<std::string> str;
    };
    std::vector<Column> cols(fields.size());
    for (std::uint64_t first = 0; first < result.rows; first += kBlock) {
      const std::uint64_t n = std::min(kBlock, result.rows - first);
      for (std::size_t f = 0; f < fields.size(); ++f) {
        switch (fields[f].type) {
          case FieldType::Float64: cols[f].f64 = reader.read_f64(table, fields[f].name, first, n); break;
          case FieldType::Int64: cols[f].i64 = reader.read_i64(table, fields[f].name, first, n); break;
          case FieldType::UInt64:
          case FieldType::UInt8: cols[f].u64 = reader.read_u64(table, fields[f].name, first, n); break;
          case FieldType::String: cols[f].str = reader.read_strings(table, fields[f].name, first, n); break;
        }
      }
      for (std::uint64_t r = 0; r < n; ++r) {
        line.clear();
        for (std::size_t f = 0; f < fields.size(); ++f) {
          if (f) line += ',';
          switch (fields[f].type) {
            case FieldType::Float64: append_number(line, cols[f].f64[r]); break;
            case FieldType::Int64: append_number(line, cols[f].i64[r]); break;
            case FieldType::UInt64:
            case FieldType::UInt8: append_number(line, cols[f].u64[r]); break;
            case FieldType::String: line += csv_quote(cols[f].str[r]); break;
          }
        }
        line += '\n';
        csv << line;
      }
    }
    csv.flush();
    if (!csv) throw RecordError("export_csv: write failed on " + result.path.string());
    out.push_back(std::move(result));
  }
  return out;
}

}  // namespace drivebench::record
