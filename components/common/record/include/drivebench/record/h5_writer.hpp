#pragma once
// H5Writer: one HDF5 file per run, tables of typed columns, SWMR so the file can
// be read while it grows and survives a killed writer up to the last flush().
// Layout: see schema.hpp / LAYOUT.md. Not thread-safe per object (AsyncRecorder
// gives it one writer thread); HDF5 calls of all objects of this library are
// serialised by one process-wide lock, because Debian's serial HDF5 is not thread-safe.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>

#include "drivebench/record/schema.hpp"

namespace drivebench::record {

class H5Writer {
 public:
  struct Options {
    std::size_t chunk_rows = 4096;  ///< rows per chunk and per buffered write (>= 1)
    int deflate_level = 1;          ///< 0 = no compression, 1..9 gzip level
    bool swmr = true;               ///< switch to SWMR write mode in start()
    bool shuffle = true;            ///< byte-shuffle filter before deflate (much better ratio on doubles)
    bool overwrite = false;         ///< replace an existing file; otherwise an existing path is an error
  };

  /// Creates the file and writes the root attributes (strings must exist before SWMR).
  /// Throws RecordError with the path in the message.
  H5Writer(const std::string& path, const std::map<std::string, std::string>& file_attributes,
           Options opts);
  H5Writer(const std::string& path, const std::map<std::string, std::string>& file_attributes)
      : H5Writer(path, file_attributes, Options{}) {}
  ~H5Writer();
  H5Writer(H5Writer&&) noexcept;
  H5Writer& operator=(H5Writer&&) noexcept;
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  /// Creates the group and its datasets; only before start(). Returns the table index.
  int add_table(const TableSpec& spec);
  /// Ends the schema; enters SWMR write mode when opts.swmr. Idempotent.
  void start();
  bool started() const noexcept;
  /// Buffers one row (row.size() must equal the table's field count) and writes
  /// whole chunks; requires start().
  void append(int table, std::span<const Cell> row);
  /// Writes buffered rows and flushes the datasets so SWMR readers (and a reader
  /// after a crash) see every row appended so far.
  void flush();
  /// flush() + close; idempotent; also done by the destructor (errors swallowed there).
  void close();

  std::uint64_t rows(int table) const;  ///< rows appended (written + buffered)
  std::size_t table_count() const noexcept;
  const TableSpec& table(int table) const;
  const std::string& path() const noexcept;
  const Options& options() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Adds (or replaces) string attributes on the root group of a closed
/// drivebench file, e.g. what is only known at the end of a run. Throws
/// RecordError naming the file.
void add_file_attributes(const std::string& path, const std::map<std::string, std::string>& attributes);

}  // namespace drivebench::record
