#include "hdf5_handle.hpp"

#include <vector>

namespace drivebench::record::detail {

std::unique_lock<std::recursive_mutex> hdf5_lock() {
  static std::recursive_mutex mutex;
  std::unique_lock<std::recursive_mutex> lock(mutex);
  // No library shutdown at exit: after a failed write (disk full) H5Fclose fails and leaves
  // the file's id half destroyed, and the shutdown's close of that id segfaulted the process
  // (`drivebench sim` exited 139 instead of 1). Every file of this library is closed by its
  // owner; before the first other HDF5 call, as the function requires.
  static const bool no_atexit = [] { return H5dont_atexit() >= 0; }();
  (void)no_atexit;
  // Debian's HDF5 keeps an error stack per thread (the AsyncRecorder's thread has its own):
  // quiet each one, or every failed call prints pages of diagnostics to stderr.
  thread_local const bool quiet = [] { return H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0; }();
  (void)quiet;
  return lock;
}

namespace {

/// A failed system call reaches the stack as "file write failed: time = ..., filename = ...,
/// file descriptor = 3, errno = 28, error message = 'No space left on device', buf = 0x..., ..."
/// (several lines): kept as "file write failed: No space left on device" (the callers name the file).
std::string system_error_text(const std::string& message) {
  const std::string key = "error message = '";
  const auto at = message.find(key);
  if (at == std::string::npos) return message;
  const auto start = at + key.size();
  const auto end = message.find('\'', start);
  return message.substr(0, message.find(':')) + ": " + message.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

}  // namespace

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
    text += system_error_text(messages[i]);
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
