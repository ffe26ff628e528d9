add_executable(drivebench-estimator main.cpp)
target_link_libraries(drivebench-estimator PRIVATE drivebench_dds)
target_compile_options(drivebench-estimator PRIVATE ${DRIVEBENCH_WARNINGS})
