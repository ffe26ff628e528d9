#include "drivebench/record/h5_writer.hpp"

#include <malloc.h>

#include <algorithm>
#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>

#include "hdf5_handle.hpp"

namespace drivebench::record {

using detail::check;
using detail::check_id;
using detail::Handle;

namespace {

/// HDF5's deflate filter runs zlib's compress2() once per chunk: ~256 KiB of
/// state allocated and freed each time. With glibc's default thresholds that
/// memory went back to the kernel after every chunk (heap trim, or munmap
/// with a TLB shoot-down on every core) and was faulted in again for the
/// next: a tenth of the NEDC sim's time. Raised thresholds keep it in the
/// process (real-time practice anyway: a locked heap should not shrink).
/// Process-wide, set once by the first writer.
void keep_freed_memory_in_the_heap() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
  });
}

/// Fixed-length NUL-padded C string type of `size` bytes (the caller closes it).
Handle string_type(std::size_t size, const std::string& what) {
  Handle t(check_id(H5Tcopy(H5T_C_S1), what), H5Tclose);
  check(H5Tset_size(t.get(), size), what);
  check(H5Tset_strpad(t.get(), H5T_STR_NULLPAD), what);
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), what);
  return t;
}

/// The dataset's type in the file (owned: strings need their own type id).
Handle file_type(const FieldSpec& f, const std::string& what) {
  switch (f.type) {
    case FieldType::Float64: return Handle(check_id(H5Tcopy(H5T_NATIVE_DOUBLE), what), H5Tclose);
    case FieldType::Int64: return Handle(check_id(H5Tcopy(H5T_NATIVE_INT64), what), H5Tclose);
    case FieldType::UInt64: return Handle(check_id(H5Tcopy(H5T_NATIVE_UINT64), what), H5Tclose);
    case FieldType::UInt8: return Handle(check_id(H5Tcopy(H5T_NATIVE_UINT8), what), H5Tclose);
    case FieldType::String: return string_type(f.length, what);
  }
  return Handle(check_id(H5Tcopy(H5T_NATIVE_DOUBLE), what), H5Tclose);
}

// Cells are buffered as 8-byte values; UInt8 columns go through HDF5's u64 -> u8
// conversion, which clips values above 255. A string column's rows are
// string_cells(length) cells each, read as strings of 8 * cells bytes that HDF5
// cuts to the file's length (the padding is NUL).
Handle memory_type(const FieldSpec& f, const std::string& what) {
  switch (f.type) {
    case FieldType::Float64: return Handle(check_id(H5Tcopy(H5T_NATIVE_DOUBLE), what), H5Tclose);
    case FieldType::Int64: return Handle(check_id(H5Tcopy(H5T_NATIVE_INT64), what), H5Tclose);
    case FieldType::UInt64:
    case FieldType::UInt8: return Handle(check_id(H5Tcopy(H5T_NATIVE_UINT64), what), H5Tclose);
    case FieldType::String: return string_type(8 * string_cells(f.length), what);
  }
  return Handle(check_id(H5Tcopy(H5T_NATIVE_DOUBLE), what), H5Tclose);
}

/// "a//b/" -> segments {a, b}; throws on an empty path or '.'/'..' segments.
std::vector<std::string> split_path(const std::string& path, const std::string& context) {
  std::vector<std::string> parts;
  std::string current;
  for (char c : path + "/") {
    if (c != '/') {
      current += c;
      continue;
    }
    if (current.empty()) continue;
    if (current == "." || current == "..")
      throw RecordError(context + ": table path '" + path + "' may not contain '.' or '..'");
    parts.push_back(std::move(current));
    current.clear();
  }
  if (parts.empty()) throw RecordError(context + ": empty table path");
  return parts;
}

struct Table {
  TableSpec spec;
  Handle group;
  std::vector<Handle> datasets;
  std::vector<Handle> memory_types;  // per field
  std::vector<std::size_t> width;    // cells per row of each field (1, or a string's cells)
  std::vector<std::size_t> offset;   // first cell of each field in a row
  std::size_t row_width = 0;         // cells per row
  // Field-major: field f's rows start at buffer[offset[f] * chunk_rows], row r of it at
  // + r * width[f] (for numbers: buffer[field * chunk_rows + row] as before).
  std::vector<Cell> buffer;
  std::size_t buffered = 0;
  std::uint64_t written = 0;  // rows already in the datasets
};

}  // namespace

struct H5Writer::Impl {
  std::string path;
  Options opts;
  Handle file;
  std::vector<Table> tables;
  Handle flushed_rows;  // kFlushedRowsDataset, made by start()
  bool started = false;
  bool closed = false;
  bool failed = false;  // a write failed (guarded)

  std::string context() const { return "H5Writer(" + path + ")"; }

  /// Runs a write; a failure (disk full) marks the writer failed and it writes nothing more:
  /// the rows of the last successful flush stay intact. The extents may already count later
  /// rows whose chunks never reached the disk (they read as zeros); SWMR mode cannot shrink
  /// them back.
  template <class F>
  void guarded(F&& write) {
    if (failed) throw RecordError(context() + ": an earlier write failed; the file holds the rows of the last flush");
    try {
      write();
    } catch (const RecordError&) {
      failed = true;
      throw;
    }
  }

  /// Writes every table's row count into flushed_rows (after its rows reached the disk).
  void write_flushed_rows() {
    if (!flushed_rows) return;
    std::vector<std::uint64_t> rows;
    for (const auto& t : tables) rows.push_back(t.written);
    const std::string what = context() + ": cannot write '" + kFlushedRowsDataset + "'";
    check(H5Dwrite(flushed_rows.get(), H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), what);
  }

  Table& table_at(int index) {
    if (index < 0 || static_cast<std::size_t>(index) >= tables.size())
      throw RecordError(context() + ": no table with index " + std::to_string(index));
    return tables[static_cast<std::size_t>(index)];
  }

  void write_buffer(Table& t) {
    if (t.buffered == 0) return;
    const auto n = static_cast<hsize_t>(t.buffered);
    const hsize_t start = t.written;
    const hsize_t new_size = start + n;
    Handle memspace(check_id(H5Screate_simple(1, &n, nullptr), "H5Screate_simple"), H5Sclose);
    for (std::size_t f = 0; f < t.datasets.size(); ++f) {
      const std::string what =
          context() + ": cannot write '" + t.spec.path + "/" + t.spec.fields[f].name + "'";
      const hid_t dset = t.datasets[f].get();
      check(H5Dset_extent(dset, &new_size), what);
      Handle filespace(check_id(H5Dget_space(dset), what), H5Sclose);
      check(H5Sselect_hyperslab(filespace.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr),
            what);
      check(H5Dwrite(dset, t.memory_types[f].get(), memspace.get(), filespace.get(),
                     H5P_DEFAULT, t.buffer.data() + t.offset[f] * opts.chunk_rows),
            what);
    }
    t.written = new_size;
    t.buffered = 0;
  }
};

H5Writer::H5Writer(const std::string& path,
                   const std::map<std::string, std::string>& file_attributes, Options opts)
    : impl_(std::make_unique<Impl>()) {
  keep_freed_memory_in_the_heap();
  impl_->path = path;
  impl_->opts = opts;
  const std::string ctx = impl_->context();
  if (opts.chunk_rows == 0) throw RecordError(ctx + ": chunk_rows must be >= 1");
  if (opts.deflate_level < 0 || opts.deflate_level > 9)
    throw RecordError(ctx + ": deflate_level must be 0..9, got " +
                      std::to_string(opts.deflate_level));
  if (file_attributes.count(kLayoutAttribute) != 0)
    throw RecordError(ctx + ": file attribute '" + std::string(kLayoutAttribute) +
                      "' is reserved");
  std::error_code ec;
  if (!opts.overwrite && std::filesystem::exists(path, ec))
    throw RecordError(ctx + ": file already exists (refusing to overwrite a recording)");

  auto lock = detail::hdf5_lock();
  // SWMR in HDF5 1.10 needs the latest file format (superblock v3, new chunk indices).
  Handle fapl(check_id(H5Pcreate(H5P_FILE_ACCESS), ctx), H5Pclose);
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), ctx);
  // Rows are only appended, so a dataset needs just the chunk being filled in its cache
  // (a flush writes it partly filled). With HDF5's default 1 MB per dataset, a SWMR writer
  // kept every finished chunk until that cache was full: the logger's resident memory grew
  // by the size of the data it wrote, up to 1 MB times the number of fields (about 150).
  // Set on the file, not per dataset: H5Fstart_swmr_write reopens the datasets with the
  // file's defaults.
  const std::size_t numeric_chunk_bytes = opts.chunk_rows * sizeof(Cell);
  check(H5Pset_cache(fapl.get(), 0, 11, 2 * numeric_chunk_bytes, 1.0), ctx);
  impl_->file = Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!impl_->file) detail::throw_hdf5(ctx + ": cannot create file");

  {
    Handle space(check_id(H5Screate(H5S_SCALAR), ctx), H5Sclose);
    Handle attr(check_id(H5Acreate2(impl_->file.get(), kLayoutAttribute, H5T_STD_I32LE,
                                    space.get(), H5P_DEFAULT, H5P_DEFAULT),
                         ctx),
                H5Aclose);
    const int version = kLayoutVersion;
    check(H5Awrite(attr.get(), H5T_NATIVE_INT, &version), ctx);
  }
  for (const auto& [name, value] : file_attributes)
    detail::write_string_attribute(impl_->file.get(), name, value, ctx);
}

H5Writer::~H5Writer() {
  if (!impl_) return;
  try {
    close();
  } catch (...) {
    // Destructors must not throw; call close() to see errors.
  }
}

H5Writer::H5Writer(H5Writer&&) noexcept = default;
H5Writer& H5Writer::operator=(H5Writer&& other) noexcept {
  if (this != &other) {
    if (impl_) {
      try {
        close();
      } catch (...) {
      }
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

int H5Writer::add_table(const TableSpec& spec) {
  if (!impl_) throw RecordError("H5Writer: used after move");
  Impl& w = *impl_;
  const std::string ctx = w.context();
  if (w.closed) throw RecordError(ctx + ": add_table after close()");
  if (w.started) throw RecordError(ctx + ": add_table('" + spec.path + "') after start()");
  const auto parts = split_path(spec.path, ctx);
  std::string path;
  for (const auto& p : parts) path += (path.empty() ? "" : "/") + p;
  for (const auto& t : w.tables)
    if (t.spec.path == path) throw RecordError(ctx + ": table '" + path + "' added twice");
  if (spec.fields.empty()) throw RecordError(ctx + ": table '" + path + "' has no fields");
  std::set<std::string> names;
  for (const auto& f : spec.fields) {
    if (f.name.empty() || f.name.find('/') != std::string::npos || f.name == "." ||
        f.name == "..")
      throw RecordError(ctx + ": table '" + path + "': bad field name '" + f.name + "'");
    if (!names.insert(f.name).second)
      throw RecordError(ctx + ": table '" + path + "': field '" + f.name + "' given twice");
    if (f.type == FieldType::String && (f.length == 0 || f.length > kMaxStringLength))
      throw RecordError(ctx + ": table '" + path + "': string field '" + f.name + "' needs a length of 1.." +
                        std::to_string(kMaxStringLength) + " bytes (got " + std::to_string(f.length) + ")");
  }

  auto lock = detail::hdf5_lock();
  const std::string what = ctx + ": cannot create table '" + path + "'";
  // Track link creation order so readers list fields in the declared order.
  Handle gcpl(check_id(H5Pcreate(H5P_GROUP_CREATE), what), H5Pclose);
  check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
        what);
  Handle group(check_id(H5Gopen2(w.file.get(), "/", H5P_DEFAULT), what), H5Gclose);
  for (const auto& p : parts) {
    const htri_t exists = H5Lexists(group.get(), p.c_str(), H5P_DEFAULT);
    check(exists, what);
    hid_t next = exists > 0 ? H5Gopen2(group.get(), p.c_str(), H5P_DEFAULT)
                            : H5Gcreate2(group.get(), p.c_str(), H5P_DEFAULT, gcpl.get(),
                                         H5P_DEFAULT);
    group = Handle(check_id(next, what + " (group '" + p + "')"), H5Gclose);
  }

  Table t;
  t.spec = spec;
  t.spec.path = path;
  for (const auto& [name, value] : spec.attributes)
    detail::write_string_attribute(group.get(), name, value, what);

  Handle dcpl(check_id(H5Pcreate(H5P_DATASET_CREATE), what), H5Pclose);
  const auto chunk = static_cast<hsize_t>(w.opts.chunk_rows);
  check(H5Pset_chunk(dcpl.get(), 1, &chunk), what);
  if (w.opts.deflate_level > 0) {
    if (w.opts.shuffle) check(H5Pset_shuffle(dcpl.get()), what);
    check(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(w.opts.deflate_level)), what);
  }
  const hsize_t zero = 0;
  const hsize_t unlimited = H5S_UNLIMITED;
  Handle space(check_id(H5Screate_simple(1, &zero, &unlimited), what), H5Sclose);
  for (const auto& f : spec.fields) {
    const std::string fwhat = what + " (field '" + f.name + "')";
    Handle ftype = file_type(f, fwhat);
    Handle dset(check_id(H5Dcreate2(group.get(), f.name.c_str(), ftype.get(), space.get(),
                                    H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                         fwhat),
                H5Dclose);
    t.memory_types.push_back(memory_type(f, fwhat));
    t.offset.push_back(t.row_width);
    t.width.push_back(cell_count(f));
    t.row_width += t.width.back();
    detail::write_string_attribute(dset.get(), "unit", f.unit, fwhat);
    detail::write_string_attribute(dset.get(), "description", f.description, fwhat);
    t.datasets.push_back(std::move(dset));
  }
  t.group = std::move(group);
  w.tables.push_back(std::move(t));
  return static_cast<int>(w.tables.size() - 1);
}

void H5Writer::start() {
  if (!impl_) throw RecordError("H5Writer: used after move");
  Impl& w = *impl_;
  if (w.closed) throw RecordError(w.context() + ": start() after close()");
  if (w.started) return;
  for (auto& t : w.tables) t.buffer.resize(w.opts.chunk_rows * t.row_width);
  {
    // Created before SWMR mode, which cannot add objects; its values are rewritten in place.
    auto lock = detail::hdf5_lock();
    const std::string what = w.context() + ": cannot create '" + kFlushedRowsDataset + "'";
    const hsize_t n = w.tables.size();
    Handle space(check_id(H5Screate_simple(1, &n, nullptr), what), H5Sclose);
    w.flushed_rows = Handle(check_id(H5Dcreate2(w.file.get(), kFlushedRowsDataset, H5T_NATIVE_UINT64, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what), H5Dclose);
    std::string paths;
    for (const auto& t : w.tables) paths += (paths.empty() ? "" : "\n") + t.spec.path;
    detail::write_string_attribute(w.flushed_rows.get(), "tables", paths, what);
    w.write_flushed_rows();
  }
  if (w.opts.swmr) {
    auto lock = detail::hdf5_lock();
    check(H5Fstart_swmr_write(w.file.get()), w.context() + ": cannot start SWMR write mode");
  }
  w.started = true;
}

bool H5Writer::started() const noexcept { return impl_ && impl_->started; }

void H5Writer::append(int table, std::span<const Cell> row) {
  if (!impl_) throw RecordError("H5Writer: used after move");
  Impl& w = *impl_;
  if (!w.started) throw RecordError(w.context() + ": append() before start()");
  if (w.closed) throw RecordError(w.context() + ": append() after close()");
  Table& t = w.table_at(table);
  const std::size_t nfields = t.spec.fields.size();
  if (row.size() != t.row_width)
    throw RecordError(w.context() + ": table '" + t.spec.path + "' has " +
                      std::to_string(nfields) + " fields, row has " + std::to_string(row.size()) +
                      " cells (expected " + std::to_string(t.row_width) + ": a string field takes several)");
  const std::size_t chunk = w.opts.chunk_rows;
  Cell* base = t.buffer.data();
  for (std::size_t f = 0; f < nfields; ++f) {
    const std::size_t wf = t.width[f];
    Cell* dst = base + t.offset[f] * chunk + t.buffered * wf;
    for (std::size_t c = 0; c < wf; ++c) dst[c] = row[t.offset[f] + c];
  }
  if (++t.buffered == chunk) {
    auto lock = detail::hdf5_lock();
    w.guarded([&] { w.write_buffer(t); });
  }
}

void H5Writer::flush() {
  if (!impl_) throw RecordError("H5Writer: used after move");
  Impl& w = *impl_;
  if (w.closed) return;
  auto lock = detail::hdf5_lock();
  w.guarded([&] {
    for (auto& t : w.tables) w.write_buffer(t);
    if (w.started && w.opts.swmr) {
      // In SWMR mode H5Dflush writes a dataset's chunks and metadata in an order that
      // keeps the file readable at every instant; the counts go last, once the rows are there.
      for (auto& t : w.tables)
        for (auto& d : t.datasets) check(H5Dflush(d.get()), w.context() + ": H5Dflush");
      w.write_flushed_rows();
      check(H5Dflush(w.flushed_rows.get()), w.context() + ": H5Dflush");
    } else {
      w.write_flushed_rows();
      check(H5Fflush(w.file.get(), H5F_SCOPE_LOCAL), w.context() + ": H5Fflush");
    }
  });
}

void H5Writer::close() {
  if (!impl_) return;
  Impl& w = *impl_;
  if (w.closed) return;
  std::string error;
  if (!w.failed) {  // after a failed write the rows of the last flush are all there is
    try {
      flush();
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  auto lock = detail::hdf5_lock();
  w.flushed_rows.reset();
  for (auto& t : w.tables) {
    for (auto& d : t.datasets) d.reset();
    for (auto& m : t.memory_types) m.reset();
    t.group.reset();
    t.buffer.clear();
    t.buffer.shrink_to_fit();
  }
  if (w.file.reset() < 0 && error.empty())
    error = w.context() + ": H5Fclose failed: " + detail::hdf5_error_text();
  w.closed = true;
  if (!error.empty()) throw RecordError(error);
}

std::uint64_t H5Writer::rows(int table) const {
  if (!impl_) throw RecordError("H5Writer: used after move");
  const Table& t = impl_->table_at(table);
  return t.written + t.buffered;
}

std::size_t H5Writer::table_count() const noexcept { return impl_ ? impl_->tables.size() : 0; }

const TableSpec& H5Writer::table(int table) const {
  if (!impl_) throw RecordError("H5Writer: used after move");
  return impl_->table_at(table).spec;
}

const std::string& H5Writer::path() const noexcept {
  static const std::string empty;
  return impl_ ? impl_->path : empty;
}

const H5Writer::Options& H5Writer::options() const noexcept {
  static const Options defaults;
  return impl_ ? impl_->opts : defaults;
}

void add_file_attributes(const std::string& path, const std::map<std::string, std::string>& attributes) {
  const std::string ctx = "'" + path + "'";
  detail::Handle file(detail::check_id(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), ctx + ": cannot open for writing"), H5Fclose);
  for (const auto& [name, value] : attributes) {
    if (H5Aexists(file.get(), name.c_str()) > 0) detail::check(H5Adelete(file.get(), name.c_str()), ctx + ": replace attribute " + name);
    detail::write_string_attribute(file.get(), name, value, ctx);
  }
  detail::check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), ctx + ": flush");
}

}  // namespace drivebench::record
