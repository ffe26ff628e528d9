add_executable(drivebench-loadgen main.cpp)
target_link_libraries(drivebench-loadgen PRIVATE drivebench_dds)
target_compile_options(drivebench-loadgen PRIVATE ${DRIVEBENCH_WARNINGS})
