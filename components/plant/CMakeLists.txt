add_executable(drivebench-plant main.cpp)
target_link_libraries(drivebench-plant PRIVATE drivebench_dds)
target_compile_options(drivebench-plant PRIVATE ${DRIVEBENCH_WARNINGS})
