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
if(TARGET bcm_tool_data)
  add_subdirectory(tools)
endif()

# Each shared library is libbcm_<module>.so.MAJOR.MINOR.PATCH with the SONAME
# libbcm_<module>.so.MAJOR.MINOR while MAJOR is 0, .so.MAJOR after
# (docs/install.md), read from the built file's dynamic section.
find_program(BCM_READELF NAMES readelf)
if(BUILD_SHARED_LIBS AND BCM_READELF)
  if(PROJECT_VERSION_MAJOR EQUAL 0)
    set(_abi "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
  else()
    set(_abi "${PROJECT_VERSION_MAJOR}")
  endif()
  foreach(_module core perception estimation cognition policy pipeline simulation evaluation)
    add_test(NAME packaging.Soname.${_module}
             COMMAND ${CMAKE_COMMAND} -DREADELF=${BCM_READELF}
                     -DLIBRARY=$<TARGET_FILE:bcm_${_module}>
                     -DSONAME=libbcm_${_module}.so.${_abi}
                     -DFILE_NAME=libbcm_${_module}.so.${PROJECT_VERSION}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_soname.cmake)
    set_tests_properties(packaging.Soname.${_module} PROPERTIES LABELS packaging)
  endforeach()
endif()

if(BCM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
