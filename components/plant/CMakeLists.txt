add_library(drivebench_plant_node STATIC plant_node.cpp)
target_include_directories(drivebench_plant_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drivebench_plant_node PUBLIC drivebench_dds)
target_compile_options(drivebench_plant_node PRIVATE ${DRIVEBENCH_WARNINGS})

add_executable(drivebench-plant main.cpp)
target_link_libraries(drivebench-plant PRIVATE drivebench_plant_node)
target_compile_options(drivebench-plant PRIVATE ${DRIVEBENCH_WARNINGS})
