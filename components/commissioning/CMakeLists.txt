# The commissioning component (automatic identification run); hosted by `drivebench identify`.
add_library(drivebench_commissioning_node STATIC commissioning_node.cpp)
target_include_directories(drivebench_commissioning_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drivebench_commissioning_node PUBLIC drivebench_dds)
target_compile_options(drivebench_commissioning_node PRIVATE ${DRIVEBENCH_WARNINGS})
