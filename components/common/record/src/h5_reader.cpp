#include "drivebench/record/h5_reader.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <set>
#include <system_error>

#include "drivebench/record/recovery.hpp"
#include "hdf5_handle.hpp"

namespace drivebench::record {

using detail::check;
using detail::check_id;
using detail::Handle;

namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "none" : out;
}

std::string format_double(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// Reads a scalar or small 1-D attribute as text: strings as they are, numbers formatted,
/// arrays joined with ','. Returns false for types it does not understand.
bool read_attribute_text(hid_t attr, std::string& out) {
  Handle type(H5Aget_type(attr), H5Tclose);
  Handle space(H5Aget_space(attr), H5Sclose);
  if (!type || !space) return false;
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) return false;
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls == H5T_STRING) {
    if (n != 1) return false;
    if (H5Tis_variable_str(type.get()) > 0) {
      Handle mem = detail::vlen_string_type();
      char* text = nullptr;
      if (H5Aread(attr, mem.get(), &text) < 0) return false;
      out = text != nullptr ? text : "";
      H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, &text);
      return true;
    }
    const std::size_t size = H5Tget_size(type.get());
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), size);
    std::string buf(size, '\0');
    if (H5Aread(attr, mem.get(), buf.data()) < 0) return false;
    buf.resize(buf.find('\0') == std::string::npos ? size : buf.find('\0'));
    out = buf;
    return true;
  }
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) return false;
  out.clear();
  if (cls == H5T_FLOAT) {
    std::vector<double> values(static_cast<std::size_t>(n));
    if (H5Aread(attr, H5T_NATIVE_DOUBLE, values.data()) < 0) return false;
    for (double v : values) out += (out.empty() ? "" : ",") + format_double(v);
  } else if (H5Tget_sign(type.get()) == H5T_SGN_NONE) {
    std::vector<std::uint64_t> values(static_cast<std::size_t>(n));
    if (H5Aread(attr, H5T_NATIVE_UINT64, values.data()) < 0) return false;
    for (auto v : values) out += (out.empty() ? "" : ",") + std::to_string(v);
  } else {
    std::vector<std::int64_t> values(static_cast<std::size_t>(n));
    if (H5Aread(attr, H5T_NATIVE_INT64, values.data()) < 0) return false;
    for (auto v : values) out += (out.empty() ? "" : ",") + std::to_string(v);
  }
  return true;
}

std::map<std::string, std::string> all_attributes(hid_t obj) {
  std::map<std::string, std::string> out;
  hsize_t idx = 0;
  H5Aiterate2(
      obj, H5_INDEX_NAME, H5_ITER_INC, &idx,
      [](hid_t loc, const char* name, const H5A_info_t*, void* data) -> herr_t {
        auto* m = static_cast<std::map<std::string, std::string>*>(data);
        Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
        std::string text;
        if (attr && read_attribute_text(attr.get(), text)) (*m)[name] = text;
        return 0;
      },
      &out);
  H5Eclear2(H5E_DEFAULT);
  return out;
}

/// Field type of a 1-D dataset, false if not one of ours; `length` gets a string's size.
bool field_type_of(hid_t dset, FieldType& out, std::size_t* length = nullptr) {
  Handle type(H5Dget_type(dset), H5Tclose);
  Handle space(H5Dget_space(dset), H5Sclose);
  if (!type || !space || H5Sget_simple_extent_ndims(space.get()) != 1) return false;
  const std::size_t size = H5Tget_size(type.get());
  switch (H5Tget_class(type.get())) {
    case H5T_FLOAT:
      if (size != 8) return false;
      out = FieldType::Float64;
      return true;
    case H5T_INTEGER: {
      const bool is_signed = H5Tget_sign(type.get()) == H5T_SGN_2;
      if (size == 8) {
        out = is_signed ? FieldType::Int64 : FieldType::UInt64;
        return true;
      }
      if (size == 1 && !is_signed) {
        out = FieldType::UInt8;
        return true;
      }
      return false;
    }
    case H5T_STRING:
      // Fixed-length strings only (what H5Writer writes); variable-length ones are not a field.
      if (H5Tis_variable_str(type.get()) > 0 || size == 0) return false;
      out = FieldType::String;
      if (length != nullptr) *length = size;
      return true;
    default: return false;
  }
}

}  // namespace

struct H5Reader::Impl {
  std::string path;
  Handle file;
  bool swmr = false;
  std::string note;
  Handle flushed;                           // kFlushedRowsDataset, if the file has it
  std::vector<std::string> flushed_tables;  // its tables, in order

  std::string context() const { return "H5Reader(" + path + ")"; }

  std::vector<std::string> table_list() const {
    std::vector<std::string> links;
    H5Lvisit(
        file.get(), H5_INDEX_NAME, H5_ITER_INC,
        [](hid_t, const char* name, const H5L_info_t* info, void* data) -> herr_t {
          if (info->type == H5L_TYPE_HARD) static_cast<std::vector<std::string>*>(data)->push_back(name);
          return 0;
        },
        &links);
    std::set<std::string> tables;
    for (const auto& link : links) {
      const auto slash = link.rfind('/');
      if (slash == std::string::npos) continue;  // datasets at the root are no table
      Handle obj(H5Oopen(file.get(), link.c_str(), H5P_DEFAULT), H5Oclose);
      if (!obj || H5Iget_type(obj.get()) != H5I_DATASET) continue;
      FieldType ft;
      if (field_type_of(obj.get(), ft)) tables.insert(link.substr(0, slash));
    }
    H5Eclear2(H5E_DEFAULT);
    return {tables.begin(), tables.end()};
  }

  /// Opens the table's group; a group without field datasets is no table. Walks only the
  /// path (reads call this per column), the whole file only to list tables in the error.
  Handle open_table(const std::string& table) const {
    Handle group;
    if (!table.empty() && table.front() != '/') {
      std::string prefix;
      bool exists = true;
      for (std::size_t pos = 0; exists && pos != std::string::npos;) {
        const auto slash = table.find('/', pos);
        prefix = table.substr(0, slash);
        exists = H5Lexists(file.get(), prefix.c_str(), H5P_DEFAULT) > 0;
        pos = slash == std::string::npos ? slash : slash + 1;
      }
      if (exists) {
        Handle obj(H5Oopen(file.get(), table.c_str(), H5P_DEFAULT), H5Oclose);
        if (obj && H5Iget_type(obj.get()) == H5I_GROUP && has_fields(obj.get()))
          group = std::move(obj);
      }
      H5Eclear2(H5E_DEFAULT);
    }
    if (!group)
      throw RecordError(context() + ": unknown table '" + table + "' (tables: " +
                        join(table_list()) + ")");
    return group;
  }

  static bool has_fields(hid_t group) {
    bool found = false;
    hsize_t idx = 0;
    H5Literate(
        group, H5_INDEX_NAME, H5_ITER_INC, &idx,
        [](hid_t g, const char* name, const H5L_info_t* info, void* data) -> herr_t {
          if (info->type != H5L_TYPE_HARD) return 0;
          Handle obj(H5Oopen(g, name, H5P_DEFAULT), H5Oclose);
          FieldType ft;
          if (obj && H5Iget_type(obj.get()) == H5I_DATASET && field_type_of(obj.get(), ft)) {
            *static_cast<bool*>(data) = true;
            return 1;  // stop
          }
          return 0;
        },
        &found);
    return found;
  }

  struct Field {
    FieldSpec spec;
    Handle dataset;
  };

  std::vector<Field> field_list(const std::string& table) const {
    Handle group = open_table(table);
    // Declared order when the writer tracked creation order (drivebench files do).
    Handle gcpl(H5Gget_create_plist(group.get()), H5Pclose);
    unsigned crt = 0;
    if (gcpl) H5Pget_link_creation_order(gcpl.get(), &crt);
    const H5_index_t order = (crt & H5P_CRT_ORDER_INDEXED) ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
    std::vector<std::string> names;
    hsize_t idx = 0;
    H5Literate(
        group.get(), order, H5_ITER_INC, &idx,
        [](hid_t, const char* name, const H5L_info_t* info, void* data) -> herr_t {
          if (info->type == H5L_TYPE_HARD) static_cast<std::vector<std::string>*>(data)->push_back(name);
          return 0;
        },
        &names);
    std::vector<Field> fields;
    for (const auto& name : names) {
      Handle obj(H5Oopen(group.get(), name.c_str(), H5P_DEFAULT), H5Oclose);
      if (!obj || H5Iget_type(obj.get()) != H5I_DATASET) continue;
      Field f;
      f.spec.name = name;
      if (!field_type_of(obj.get(), f.spec.type, &f.spec.length)) continue;
      auto attrs = all_attributes(obj.get());
      f.spec.unit = attrs["unit"];
      f.spec.description = attrs["description"];
      // See rows a live SWMR writer flushed since. The dataset must be open through this one
      // id only: HDF5 1.10.8's H5Drefresh with a second open id of the same dataset corrupts
      // the cached chunk index (every chunk then reads back as the first one).
      if (swmr) H5Drefresh(obj.get());
      f.dataset = std::move(obj);
      fields.push_back(std::move(f));
    }
    H5Eclear2(H5E_DEFAULT);
    return fields;
  }

  static std::uint64_t length(hid_t dset) {
    Handle space(H5Dget_space(dset), H5Sclose);
    hsize_t n = 0;
    if (!space || H5Sget_simple_extent_dims(space.get(), &n, nullptr) != 1) return 0;
    return n;
  }

  /// The shortest column, and no more than the writer's last flush counted (flushed_rows):
  /// the extents of a killed or failed writer may count rows that never reached the disk.
  std::uint64_t row_count(const std::string& table, const std::vector<Field>& fields) const {
    if (fields.empty()) return 0;
    std::uint64_t n = UINT64_MAX;
    for (const auto& f : fields) n = std::min(n, length(f.dataset.get()));
    return std::min(n, flushed_rows(table));
  }

  /// The table's count in kFlushedRowsDataset; UINT64_MAX when the file has none (older files,
  /// other writers).
  std::uint64_t flushed_rows(const std::string& table) const {
    if (!flushed) return UINT64_MAX;
    auto it = std::find(flushed_tables.begin(), flushed_tables.end(), table);
    if (it == flushed_tables.end()) return UINT64_MAX;
    if (swmr) H5Drefresh(flushed.get());
    std::vector<std::uint64_t> rows(flushed_tables.size());
    if (H5Dread(flushed.get(), H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()) < 0) {
      H5Eclear2(H5E_DEFAULT);
      return UINT64_MAX;
    }
    return rows[static_cast<std::size_t>(it - flushed_tables.begin())];
  }

  /// Opens kFlushedRowsDataset if the file has one (with its `tables` attribute).
  void open_flushed_rows() {
    if (H5Lexists(file.get(), kFlushedRowsDataset, H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return;
    }
    Handle d(H5Dopen2(file.get(), kFlushedRowsDataset, H5P_DEFAULT), H5Dclose);
    if (!d) {
      H5Eclear2(H5E_DEFAULT);
      return;
    }
    const auto attrs = all_attributes(d.get());
    const auto it = attrs.find("tables");
    if (it == attrs.end()) return;
    std::vector<std::string> names;
    std::string line;
    for (char c : it->second + "\n") {
      if (c != '\n') {
        line += c;
      } else {
        names.push_back(line);
        line.clear();
      }
    }
    if (static_cast<std::uint64_t>(names.size()) != length(d.get())) return;
    flushed_tables = std::move(names);
    flushed = std::move(d);
  }

  /// The field named `field` of `table`, or an error that lists the table's fields.
  const Field& find_field(const std::vector<Field>& fields, const std::string& table,
                          const std::string& field) const {
    std::vector<std::string> names;
    for (const auto& f : fields) {
      if (f.spec.name == field) return f;
      names.push_back(f.spec.name);
    }
    throw RecordError(context() + ": unknown field '" + field + "' in table '" + table +
                      "' (fields: " + join(names) + ")");
  }

  template <class T>
  std::vector<T> read(const std::string& table, const std::string& field, std::uint64_t first,
                      std::uint64_t count, hid_t memtype, std::initializer_list<FieldType> ok,
                      const char* wanted) const {
    auto lock = detail::hdf5_lock();
    const auto fields = field_list(table);
    const Field* match = &find_field(fields, table, field);
    if (std::find(ok.begin(), ok.end(), match->spec.type) == ok.end())
      throw RecordError(context() + ": field '" + table + "/" + field + "' is " +
                        std::string(to_string(match->spec.type)) + ", cannot read it as " +
                        wanted);
    const std::uint64_t rows = row_count(table, fields);
    if (first >= rows) return {};
    const hsize_t n = std::min<std::uint64_t>(count, rows - first);
    std::vector<T> out(n);
    if (n == 0) return out;
    const std::string what = context() + ": cannot read '" + table + "/" + field + "'";
    const hsize_t start = first;
    Handle filespace(check_id(H5Dget_space(match->dataset.get()), what), H5Sclose);
    check(H5Sselect_hyperslab(filespace.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr), what);
    Handle memspace(check_id(H5Screate_simple(1, &n, nullptr), what), H5Sclose);
    check(H5Dread(match->dataset.get(), memtype, memspace.get(), filespace.get(), H5P_DEFAULT,
                  out.data()),
          what);
    return out;
  }

  std::vector<std::string> read_strings(const std::string& table, const std::string& field,
                                        std::uint64_t first, std::uint64_t count) const {
    auto lock = detail::hdf5_lock();
    const auto fields = field_list(table);
    const Field* match = &find_field(fields, table, field);
    if (match->spec.type != FieldType::String)
      throw RecordError(context() + ": field '" + table + "/" + field + "' is " +
                        std::string(to_string(match->spec.type)) + ", cannot read it as string");
    const std::uint64_t rows = row_count(table, fields);
    if (first >= rows) return {};
    const hsize_t n = std::min<std::uint64_t>(count, rows - first);
    const std::size_t len = match->spec.length;
    const std::string what = context() + ": cannot read '" + table + "/" + field + "'";
    Handle mem(check_id(H5Tcopy(H5T_C_S1), what), H5Tclose);
    check(H5Tset_size(mem.get(), len), what);
    check(H5Tset_strpad(mem.get(), H5T_STR_NULLPAD), what);
    // Same character set as the file (HDF5 refuses to convert between ASCII and UTF-8).
    {
      Handle ftype(check_id(H5Dget_type(match->dataset.get()), what), H5Tclose);
      check(H5Tset_cset(mem.get(), H5Tget_cset(ftype.get())), what);
    }
    std::string buf(n * len, '\0');
    const hsize_t start = first;
    Handle filespace(check_id(H5Dget_space(match->dataset.get()), what), H5Sclose);
    check(H5Sselect_hyperslab(filespace.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr), what);
    Handle memspace(check_id(H5Screate_simple(1, &n, nullptr), what), H5Sclose);
    check(H5Dread(match->dataset.get(), mem.get(), memspace.get(), filespace.get(), H5P_DEFAULT, buf.data()), what);
    std::vector<std::string> out(n);
    for (hsize_t i = 0; i < n; ++i) {
      std::string v = buf.substr(i * len, len);
      const auto end = v.find('\0');  // NUL padding (and NUL termination of other writers)
      if (end != std::string::npos) v.resize(end);
      out[i] = std::move(v);
    }
    return out;
  }

  bool try_open(const std::string& file_path, unsigned flags) {
    file = Handle(H5Fopen(file_path.c_str(), flags, H5P_DEFAULT), H5Fclose);
    if (!file) return false;
    swmr = (flags & H5F_ACC_SWMR_READ) != 0;
    return true;
  }
};

H5Reader::H5Reader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  const std::string ctx = impl_->context();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw RecordError(ctx + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw RecordError(ctx + ": not a regular file");

  auto lock = detail::hdf5_lock();
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw RecordError(ctx + ": not an HDF5 file");
  }
  // (1) SWMR read also opens the file of a live or killed SWMR writer; (2) plain read for
  // files without SWMR support.
  if (!impl_->try_open(path, H5F_ACC_RDONLY | H5F_ACC_SWMR_READ) &&
      !impl_->try_open(path, H5F_ACC_RDONLY)) {
    const std::string cause = detail::hdf5_error_text();
    // (3) A killed non-SWMR writer leaves "open for write" status flags in the superblock.
    // Clear them on a private copy, never on the user's file.
    std::string tmpl = (std::filesystem::temp_directory_path() / "drivebench-recovered-XXXXXX.h5").string();
    const int fd = mkstemps(tmpl.data(), 3);
    std::string why;
    if (fd < 0) {
      why = "cannot create a temporary copy";
    } else {
      ::close(fd);
      std::filesystem::copy_file(path, tmpl, std::filesystem::copy_options::overwrite_existing, ec);
      if (ec) why = "cannot copy to " + tmpl + ": " + ec.message();
      if (why.empty()) {
        try {
          clear_writer_flags(tmpl);
        } catch (const RecordError& e) {
          why = e.what();
        }
      }
      if (why.empty() && !impl_->try_open(tmpl, H5F_ACC_RDONLY))
        why = "still unreadable after " + recovery_command(tmpl) + ": " + detail::hdf5_error_text();
      std::filesystem::remove(tmpl, ec);  // the open file stays readable after unlink
    }
    if (!why.empty())
      throw RecordError(ctx + ": cannot open (" + cause + "); recovery failed: " + why);
    impl_->note = "the file's writer did not close it (status flags set: " + cause +
                  "); read a copy on which `h5clear -s --increment` cleared the flags, the file "
                  "itself is unchanged -- `drivebench recover " + path +
                  "` writes a copy that every HDF5 tool opens";
  }

  const hid_t root = impl_->file.get();
  if (H5Aexists(root, kLayoutAttribute) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw RecordError(ctx + ": not a drivebench file (no root attribute '" +
                      std::string(kLayoutAttribute) + "')");
  }
  Handle attr(check_id(H5Aopen(root, kLayoutAttribute, H5P_DEFAULT), ctx), H5Aclose);
  int version = 0;
  check(H5Aread(attr.get(), H5T_NATIVE_INT, &version), ctx + ": cannot read layout version");
  if (version < 1 || version > kLayoutVersion)
    throw RecordError(ctx + ": drivebench layout " + std::to_string(version) +
                      " is not supported (this build reads layout " +
                      std::to_string(kLayoutVersion) + ")");
  impl_->open_flushed_rows();
}

H5Reader::~H5Reader() {
  if (impl_) {
    auto lock = detail::hdf5_lock();
    impl_->flushed.reset();
    impl_->file.reset();
  }
}
H5Reader::H5Reader(H5Reader&&) noexcept = default;
H5Reader& H5Reader::operator=(H5Reader&& other) noexcept {
  if (this != &other) {
    if (impl_) {
      auto lock = detail::hdf5_lock();
      impl_->flushed.reset();
      impl_->file.reset();
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

std::vector<std::string> H5Reader::tables() const {
  auto lock = detail::hdf5_lock();
  return impl_->table_list();
}

std::vector<FieldSpec> H5Reader::fields(const std::string& table) const {
  auto lock = detail::hdf5_lock();
  std::vector<FieldSpec> out;
  for (auto& f : impl_->field_list(table)) out.push_back(std::move(f.spec));
  return out;
}

std::vector<double> H5Reader::read_f64(const std::string& table, const std::string& field,
                                       std::uint64_t first, std::uint64_t count) const {
  return impl_->read<double>(table, field, first, count, H5T_NATIVE_DOUBLE,
                             {FieldType::Float64, FieldType::Int64, FieldType::UInt64,
                              FieldType::UInt8},
                             "float64");
}
std::vector<std::int64_t> H5Reader::read_i64(const std::string& table, const std::string& field,
                                             std::uint64_t first, std::uint64_t count) const {
  return impl_->read<std::int64_t>(table, field, first, count, H5T_NATIVE_INT64,
                                   {FieldType::Int64, FieldType::UInt8}, "int64");
}
std::vector<std::uint64_t> H5Reader::read_u64(const std::string& table, const std::string& field,
                                              std::uint64_t first, std::uint64_t count) const {
  return impl_->read<std::uint64_t>(table, field, first, count, H5T_NATIVE_UINT64,
                                    {FieldType::UInt64, FieldType::UInt8}, "uint64");
}
std::vector<double> H5Reader::read_f64(const std::string& table, const std::string& field) const {
  return read_f64(table, field, 0, UINT64_MAX);
}
std::vector<std::int64_t> H5Reader::read_i64(const std::string& table,
                                             const std::string& field) const {
  return read_i64(table, field, 0, UINT64_MAX);
}
std::vector<std::uint64_t> H5Reader::read_u64(const std::string& table,
                                              const std::string& field) const {
  return read_u64(table, field, 0, UINT64_MAX);
}

std::vector<std::string> H5Reader::read_strings(const std::string& table, const std::string& field,
                                                std::uint64_t first, std::uint64_t count) const {
  return impl_->read_strings(table, field, first, count);
}
std::vector<std::string> H5Reader::read_strings(const std::string& table,
                                                const std::string& field) const {
  return read_strings(table, field, 0, UINT64_MAX);
}

std::string H5Reader::file_attribute(const std::string& name) const {
  auto lock = detail::hdf5_lock();
  const auto attrs = all_attributes(impl_->file.get());
  auto it = attrs.find(name);
  if (it == attrs.end()) {
    std::vector<std::string> names;
    for (const auto& [k, v] : attrs) names.push_back(k);
    throw RecordError(impl_->context() + ": no file attribute '" + name + "' (attributes: " +
                      join(names) + ")");
  }
  return it->second;
}

std::map<std::string, std::string> H5Reader::file_attributes() const {
  auto lock = detail::hdf5_lock();
  return all_attributes(impl_->file.get());
}

std::map<std::string, std::string> H5Reader::table_attributes(const std::string& table) const {
  auto lock = detail::hdf5_lock();
  Handle group = impl_->open_table(table);
  return all_attributes(group.get());
}

std::uint64_t H5Reader::rows(const std::string& table) const {
  auto lock = detail::hdf5_lock();
  return impl_->row_count(table, impl_->field_list(table));
}

const std::string& H5Reader::path() const noexcept { return impl_->path; }
bool H5Reader::swmr() const noexcept { return impl_->swmr; }
const std::string& H5Reader::recovery_note() const noexcept { return impl_->note; }

}  // namespace drivebench::record
