include(GoogleTest)

# Helpers shared by the tests: where the real data is, temporary folders.
add_library(bcm_testing STATIC testing/run_tool.cc testing/test_data.cc)
target_include_directories(bcm_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(bcm_testing PUBLIC BCM_SHARED_DIR_DEFAULT="${BCM_SHARED_DIR}"
                                              BCM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bcm_testing PUBLIC bcm::core GTest::gtest)
bcm_set_warnings(bcm_testing)

add_subdirectory(core)
add_subdirectory(perception)
add_subdirectory(estimation)
add_subdirectory(cognition)
add_subdirectory(policy)
add_subdirectory(pipeline)
add_subdirectory(simulation)
add_subdirectory(evaluation)
add_subdirectory(integration)

if(BCM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
