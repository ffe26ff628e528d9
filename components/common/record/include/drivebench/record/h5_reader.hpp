#pragma once
// H5Reader: reads a drivebench run file (layout: schema.hpp / LAYOUT.md), also while a
// SWMR writer is still appending, and after the writer was killed.
//
// Opening order: (1) H5Fopen(RDONLY | SWMR_READ) -- works for finished files and for files of
// a live or SIGKILLed SWMR writer (HDF5 1.10 skips the "already open for write" check for SWMR
// readers when the SWMR-write flag is set); (2) plain RDONLY (files of other tools); (3) if the
// file still refuses because a killed non-SWMR writer left its status flags set, the file is
// copied to the temp directory, `h5clear -s --increment` (hdf5-tools, recovery.hpp) is run on
// the copy and the copy is read (the original is never modified); recovery_note() then says so.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "drivebench/record/schema.hpp"

namespace drivebench::record {

class H5Reader {
 public:
  /// Throws RecordError naming the path for: missing file, not an HDF5 file, not a drivebench file
  /// (no root attribute drivebench_layout), a newer layout, or a file HDF5 cannot open.
  explicit H5Reader(const std::string& path);
  ~H5Reader();
  H5Reader(H5Reader&&) noexcept;
  H5Reader& operator=(H5Reader&&) noexcept;
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  /// Group paths (no leading '/') that hold datasets, sorted by name.
  std::vector<std::string> tables() const;
  /// Fields in their declared order; throws naming the table if unknown.
  std::vector<FieldSpec> fields(const std::string& table) const;

  // Whole columns, trimmed to rows(table) so all columns of a table line up.
  // read_f64 converts any field type; read_i64 accepts Int64 and UInt8 fields; read_u64 UInt64
  // and UInt8. Throws naming table/field if unknown or of an unconvertible type.
  std::vector<double> read_f64(const std::string& table, const std::string& field) const;
  std::vector<std::int64_t> read_i64(const std::string& table, const std::string& field) const;
  std::vector<std::uint64_t> read_u64(const std::string& table, const std::string& field) const;
  // Row ranges [first, first + count), clipped to rows(table) (for streaming big files).
  std::vector<double> read_f64(const std::string& table, const std::string& field,
                               std::uint64_t first, std::uint64_t count) const;
  std::vector<std::int64_t> read_i64(const std::string& table, const std::string& field,
                                     std::uint64_t first, std::uint64_t count) const;
  std::vector<std::uint64_t> read_u64(const std::string& table, const std::string& field,
                                      std::uint64_t first, std::uint64_t count) const;

  /// A String field's values (NUL padding removed); throws naming table/field if unknown or
  /// not a string field.
  std::vector<std::string> read_strings(const std::string& table, const std::string& field) const;
  std::vector<std::string> read_strings(const std::string& table, const std::string& field,
                                        std::uint64_t first, std::uint64_t count) const;

  /// A root attribute as text (numbers are formatted); throws naming it if missing.
  std::string file_attribute(const std::string& name) const;
  std::map<std::string, std::string> file_attributes() const;
  std::map<std::string, std::string> table_attributes(const std::string& table) const;
  /// Rows of the table: the shortest of its columns (a live writer extends them one by one).
  /// With a live SWMR writer each call sees the rows flushed so far.
  std::uint64_t rows(const std::string& table) const;

  const std::string& path() const noexcept;
  bool swmr() const noexcept;  ///< opened in SWMR-read mode
  /// Empty, or what was done to open the file (e.g. h5clear -s --increment on a temporary copy).
  const std::string& recovery_note() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drivebench::record
