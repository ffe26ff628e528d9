add_executable(drivebench-controller main.cpp)
target_link_libraries(drivebench-controller PRIVATE drivebench_dds)
target_compile_options(drivebench-controller PRIVATE ${DRIVEBENCH_WARNINGS})
