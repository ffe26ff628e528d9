add_library(drivebench_logger_node STATIC logger_node.cpp)
target_include_directories(drivebench_logger_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drivebench_logger_node PUBLIC drivebench_dds)
target_compile_options(drivebench_logger_node PRIVATE ${DRIVEBENCH_WARNINGS})

add_executable(drivebench-logger main.cpp)
target_link_libraries(drivebench-logger PRIVATE drivebench_logger_node)
target_compile_options(drivebench-logger PRIVATE ${DRIVEBENCH_WARNINGS})
