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
//                          type H5T_NATIVE_DOUBLE / INT64 / UINT64 / UINT8 by FieldType;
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

enum class FieldType : std::uint8_t { Float64, Int64, UInt64, UInt8 };

std::string_view to_string(FieldType type) noexcept;

struct FieldSpec {
  std::string name;
  FieldType type = FieldType::Float64;
  std::string unit;
  std::string description;
};

struct TableSpec {
  std::string path;  ///< group path, e.g. "drive0/measurements" (nested groups)
  std::vector<FieldSpec> fields;
  std::map<std::string, std::string> attributes;
};

/// One value of a row, typed by the FieldSpec at the same index. UInt8 fields
/// are passed in u64; values above 255 are stored as 255 (HDF5 clips on conversion).
union Cell {
  double f64;
  std::int64_t i64;
  std::uint64_t u64;
};
static_assert(sizeof(Cell) == 8);

inline Cell f64(double v) noexcept { Cell c; c.f64 = v; return c; }
inline Cell i64(std::int64_t v) noexcept { Cell c; c.i64 = v; return c; }
inline Cell u64(std::uint64_t v) noexcept { Cell c; c.u64 = v; return c; }

/// Every error of this library (bad file, unknown table/field, HDF5 failure).
struct RecordError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace drivebench::record
