#pragma once
// Private HDF5 helpers: RAII ids, the process-wide lock, error text. Not installed.
#include <hdf5.h>

#include <mutex>
#include <string>
#include <utility>

#include "drivebench/record/schema.hpp"

namespace drivebench::record::detail {

/// Owns one HDF5 id and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) noexcept : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
      closer_ = o.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const noexcept { return id_; }
  explicit operator bool() const noexcept { return id_ >= 0; }
  /// Closes now; returns the close status (negative = failed).
  herr_t reset() noexcept {
    herr_t status = 0;
    if (id_ >= 0 && closer_ != nullptr) status = closer_(id_);
    id_ = -1;
    return status;
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

/// Debian's HDF5 is built without thread safety: every HDF5 call of this library runs under
/// this one lock. Taking it the first time also turns off HDF5's automatic error printing
/// (errors become RecordError exceptions with the HDF5 message instead).
std::unique_lock<std::recursive_mutex> hdf5_lock();

/// The innermost messages of the current HDF5 error stack ("" if empty); clears the stack.
std::string hdf5_error_text();

/// Throws RecordError("<what>: <HDF5 message>").
[[noreturn]] void throw_hdf5(const std::string& what);

/// Checks an id or status returned by HDF5, throwing with `what` on failure.
inline hid_t check_id(hid_t id, const std::string& what) {
  if (id < 0) throw_hdf5(what);
  return id;
}
inline void check(herr_t status, const std::string& what) {
  if (status < 0) throw_hdf5(what);
}

/// Variable-length UTF-8 string type.
Handle vlen_string_type();
/// Writes a scalar variable-length string attribute on `obj`.
void write_string_attribute(hid_t obj, const std::string& name, const std::string& value,
                            const std::string& context);

}  // namespace drivebench::record::detail
