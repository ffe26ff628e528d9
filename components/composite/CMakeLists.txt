add_executable(drivebench-composite main.cpp)
target_link_libraries(drivebench-composite PRIVATE drivebench_plant_node drivebench_estimator_node drivebench_controller_node
                      drivebench_loadgen_node drivebench_logger_node)
target_compile_options(drivebench-composite PRIVATE ${DRIVEBENCH_WARNINGS})
