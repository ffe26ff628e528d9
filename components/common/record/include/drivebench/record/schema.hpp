#pragma once
// Table schema shared by H5Writer, H5Reader and AsyncRecorder.
//
// File layout (also in components/common/record/LAYOUT.md):
//   /                      root group; attributes:
//                            drivebench_layout = 1 (int32)  -- marks a drivebench file
//                            every file attribute given to H5Writer, as a variable-length
//                            UTF-8 string (e.g. drivebench_version, config = full YAML text,
//                            start_time, host)
//   /<table path>/         one group per table, nested ("drive0/measurements" is the group
//                          measurements inside drive0); the table attributes are
//                          variable-length UTF-8 string attributes of this group; link
//                          creation order is tracked so fields keep their declared order
//   /<table path>/<field>  one 1-D dataset per field, all of the same length (the rows),
//                          chunked (chunk_rows), shuffle + deflate, extendible (H5S_UNLIMITED),
//                          type H5T_NATIVE_DOUBLE / INT64 / UINT64 / UINT8 by FieldType, or a
//                          fixed-length string (H5T_C_S1, NULLPAD, FieldSpec::length bytes);
//                          attributes `unit` and `description` (variable-length strings)
// Files are written with libver bounds LATEST (superblock v3), as SWMR needs.
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace drivebench::record {

/// Version of the layout above, stored as the root attribute `drivebench_layout`.
inline constexpr int kLayoutVersion = 1;
inline constexpr const char* kLayoutAttribute = "drivebench_layout";
/// Root dataset uint64[tables]: each table's rows at the writer's last successful flush, in the
/// order of its string attribute `tables` (table paths, one per line). Readers count no more
/// rows than that: after a killed writer or a failed write (disk full) the extents may count
/// rows whose chunks never reached the disk.
inline constexpr const char* kFlushedRowsDataset = "flushed_rows";

enum class FieldType : std::uint8_t { Float64, Int64, UInt64, UInt8, String };

std::string_view to_string(FieldType type) noexcept;

struct FieldSpec {
  std::string name;
  FieldType type = FieldType::Float64;
  std::string unit;
  std::string description;
  /// String fields: fixed length in bytes (1..65536; longer texts are cut to it, shorter ones
  /// padded with NUL). Fixed-length, because rows travel through AsyncRecorder's preallocated
  /// queue as plain cells and h5py, MATLAB and Octave read fixed strings directly. 0 otherwise.
  std::size_t length = 0;
};

struct TableSpec {
  std::string path;  ///< group path, e.g. "drive0/measurements" (nested groups)
  std::vector<FieldSpec> fields;
  std::map<std::string, std::string> attributes;
};

/// One value of a row. A numeric field takes one cell, typed by its FieldSpec; UInt8 fields
/// are passed in u64 and values above 255 are stored as 255 (HDF5 clips on conversion).
/// A String field of `length` bytes takes string_cells(length) consecutive cells that hold
/// the bytes (put_string), so a row stays a flat, copyable array of cells.
union Cell {
  double f64;
  std::int64_t i64;
  std::uint64_t u64;
  char bytes[8];
};
static_assert(sizeof(Cell) == 8);

inline Cell f64(double v) noexcept { Cell c; c.f64 = v; return c; }
inline Cell i64(std::int64_t v) noexcept { Cell c; c.i64 = v; return c; }
inline Cell u64(std::uint64_t v) noexcept { Cell c; c.u64 = v; return c; }

inline constexpr std::size_t kMaxStringLength = 65536;
/// Cells that hold a string of `length` bytes.
inline constexpr std::size_t string_cells(std::size_t length) noexcept { return (length + 7) / 8; }
/// Cells the field takes in a row (1 for numbers).
inline std::size_t cell_count(const FieldSpec& f) noexcept {
  return f.type == FieldType::String ? string_cells(f.length) : 1;
}
/// Cells of a whole row of the table.
inline std::size_t row_cells(const std::vector<FieldSpec>& fields) noexcept {
  std::size_t n = 0;
  for (const auto& f : fields) n += cell_count(f);
  return n;
}
/// Writes `text` into out[0 .. string_cells(length)): cut to `length` bytes, NUL padded.
/// Returns the number of cells used. No allocation.
inline std::size_t put_string(Cell* out, std::size_t length, std::string_view text) noexcept {
  const std::size_t cells = string_cells(length);
  for (std::size_t i = 0; i < cells; ++i) out[i].u64 = 0;
  const std::size_t n = text.size() < length ? text.size() : length;
  for (std::size_t i = 0; i < n; ++i) out[i / 8].bytes[i % 8] = text[i];
  return cells;
}

/// Every error of this library (bad file, unknown table/field, HDF5 failure).
struct RecordError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace drivebench::record
