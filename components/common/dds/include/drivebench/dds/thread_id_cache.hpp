#pragma once

namespace drivebench::dds {

/// True when the process-wide syscall() that Fast DDS calls is drivebench's
/// (gettid answered from a per-thread cache, src/thread_id_cache.cpp), i.e.
/// the executable's definition won the symbol lookup over the C library's,
/// and DRIVEBENCH_GETTID_SYSCALL=1 did not turn the cache off.
/// Participant calls it, which also keeps the object file in every link.
bool thread_id_cache_active();

}  // namespace drivebench::dds
