# Tests of the YAML loading layer (components/common/config).
file(GLOB CONFIG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(config_tests ${CONFIG_TEST_SOURCES})
target_link_libraries(config_tests PRIVATE drivebench_config GTest::gtest_main)
target_compile_definitions(config_tests PRIVATE DRIVEBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(config_tests DISCOVERY_TIMEOUT 60)
