# Shared layers of the processes: config (the one place that reads YAML),
# record (HDF5, no DDS) and dds (the one place that knows Fast DDS).
add_subdirectory(config)
add_subdirectory(record)
add_subdirectory(dds)
