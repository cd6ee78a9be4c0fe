bcm_add_test(simulation geometry SOURCES geometry_test.cc DEPS bcm::simulation)
bcm_add_test(simulation body_model SOURCES body_model_test.cc DEPS bcm::simulation)
bcm_add_test(simulation laser_model SOURCES laser_model_test.cc DEPS bcm::simulation)
bcm_add_test(simulation camera_model SOURCES camera_model_test.cc DEPS bcm::simulation)
bcm_add_test(simulation world SOURCES world_test.cc DEPS bcm::simulation)
bcm_add_test(simulation eth_ucy_reader SOURCES eth_ucy_reader_test.cc DEPS bcm::simulation)
bcm_add_test(simulation robot SOURCES robot_test.cc DEPS bcm::simulation)
bcm_add_test(simulation visitor SOURCES visitor_test.cc DEPS bcm::simulation)
bcm_add_test(simulation scenario SOURCES scenario_test.cc DEPS bcm::simulation)
bcm_add_test(simulation simulator SOURCES simulator_test.cc DEPS bcm::simulation bcm::estimation)
bcm_add_test(simulation skeleton_dataset SOURCES skeleton_dataset_test.cc DEPS bcm::simulation)
# The crowd benchmark's scenario on the shared ETH/UCY sequences and `bcm
# simulate --builtin crowd` (docs/crowd-benchmark.md); reads shared data,
# hence the integration label too.
add_executable(simulation_crowd_scenario_test crowd_scenario_test.cc)
target_link_libraries(simulation_crowd_scenario_test
  PRIVATE bcm::simulation bcm::estimation bcm_testing GTest::gtest GTest::gtest_main)
bcm_set_warnings(simulation_crowd_scenario_test)
if(TARGET bcm_tool)
  target_compile_definitions(simulation_crowd_scenario_test PRIVATE BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
  add_dependencies(simulation_crowd_scenario_test bcm_tool)
endif()
gtest_discover_tests(simulation_crowd_scenario_test
  TEST_PREFIX "simulation."
  TEST_LIST simulation_crowd_scenario_TESTS
  PROPERTIES ENVIRONMENT "BCM_SHARED_DIR=${BCM_SHARED_DIR}"
  DISCOVERY_TIMEOUT 60)
# Two labels: a list cannot pass through gtest_discover_tests' PROPERTIES,
# so they are set on the discovered tests by a script ctest reads after them.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/crowd_scenario_labels.cmake
  "set_tests_properties(\${simulation_crowd_scenario_TESTS} PROPERTIES LABELS \"simulation;integration\")\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/crowd_scenario_labels.cmake)
