add_executable(drivebench-logger main.cpp)
target_link_libraries(drivebench-logger PRIVATE drivebench_dds)
target_compile_options(drivebench-logger PRIVATE ${DRIVEBENCH_WARNINGS})
