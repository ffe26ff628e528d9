#pragma once
// Makes the file of a killed writer readable by every HDF5 tool, without losing a row.
//
// A writer that did not close its file leaves the superblock's "open for write" status flags set,
// so h5dump, h5py (without swmr=True), MATLAB and Octave refuse it. `h5clear -s` (without --increment) clears them, but
// it also keeps the end-of-allocation the superblock holds, which a SWMR writer updates only at
// close: the tool then truncates the file to that stale size and cuts off everything written since
// (2.2 MB of a killed logger's file became 48 KB, "addr overflow"). `h5clear -s --increment` moves
// the end-of-allocation past the file's end first, so every byte stays. These functions run that
// form, and by default on a copy: the user's file is changed only on request.
#include <string>

namespace drivebench::record {

/// The command the tools run on a copy: "h5clear -s --increment FILE" (package hdf5-tools).
std::string recovery_command(const std::string& file);

/// Runs recovery_command on `file` itself, then checks that HDF5 opens it without SWMR.
/// Throws RecordError naming the file and why (h5clear missing or failed, still unreadable).
void clear_writer_flags(const std::string& file);

/// Where recover_copy puts the copy by default: "<dir>/<stem>.recovered.h5".
std::string recovered_path(const std::string& source);

/// Copies `source` to `target` (an existing target is an error) and clears the copy's flags;
/// `source` is not modified. Throws RecordError naming the file and why.
void recover_copy(const std::string& source, const std::string& target);

}  // namespace drivebench::record
