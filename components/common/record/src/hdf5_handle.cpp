#include "hdf5_handle.hpp"

#include <vector>

namespace drivebench::record::detail {

std::unique_lock<std::recursive_mutex> hdf5_lock() {
  static std::recursive_mutex mutex;
  std::unique_lock<std::recursive_mutex> lock(mutex);
  static const bool quiet = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)quiet;
  return lock;
}

std::string hdf5_error_text() {
  std::vector<std::string> messages;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto* out = static_cast<std::vector<std::string>*>(data);
        if (e->desc != nullptr && *e->desc != '\0') out->emplace_back(e->desc);
        return 0;
      },
      &messages);
  H5Eclear2(H5E_DEFAULT);
  // Upward = innermost first; the two innermost messages carry the cause
  // (e.g. "unable to open file: ... errno = 2 ...").
  std::string text;
  for (std::size_t i = 0; i < messages.size() && i < 2; ++i) {
    if (!text.empty()) text += "; ";
    text += messages[i];
  }
  return text;
}

void throw_hdf5(const std::string& what) {
  const std::string cause = hdf5_error_text();
  throw RecordError(cause.empty() ? what : what + ": " + cause);
}

Handle vlen_string_type() {
  Handle type(check_id(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
  check(H5Tset_size(type.get(), H5T_VARIABLE), "H5Tset_size");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset");
  return type;
}

void write_string_attribute(hid_t obj, const std::string& name, const std::string& value,
                            const std::string& context) {
  const std::string what = context + ": cannot write attribute '" + name + "'";
  Handle type = vlen_string_type();
  Handle space(check_id(H5Screate(H5S_SCALAR), what), H5Sclose);
  Handle attr(check_id(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                  H5P_DEFAULT),
                       what),
              H5Aclose);
  const char* text = value.c_str();
  check(H5Awrite(attr.get(), type.get(), &text), what);
}

}  // namespace drivebench::record::detail

namespace drivebench::record {

std::string_view to_string(FieldType type) noexcept {
  switch (type) {
    case FieldType::Float64: return "float64";
    case FieldType::Int64: return "int64";
    case FieldType::UInt64: return "uint64";
    case FieldType::UInt8: return "uint8";
    case FieldType::String: return "string";
  }
  return "unknown";
}

}  // namespace drivebench::record
