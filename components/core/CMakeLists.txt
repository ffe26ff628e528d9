# Pure algorithms and physics: C++ and Eigen only, no DDS, no I/O.
# Sources are globbed so that each algorithm can be added as its own file pair.
file(GLOB DRIVEBENCH_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(drivebench_core STATIC ${DRIVEBENCH_CORE_SOURCES})
target_include_directories(drivebench_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(drivebench_core PUBLIC Eigen3::Eigen)
target_compile_options(drivebench_core PRIVATE ${DRIVEBENCH_WARNINGS})
