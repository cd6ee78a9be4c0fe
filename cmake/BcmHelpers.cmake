# Shared settings for every bcm target.

# bcm_set_warnings(target): the project's warning set; -Werror with BCM_WERROR.
function(bcm_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
                                           -Wno-sign-compare)
  if(BCM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(BCM_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined
                                             -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# bcm_add_module(NAME name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates target bcm_<name> with alias bcm::<name>, public headers in
# <name>/include/bcm/<name>/, and installs it into the bcm export set.
function(bcm_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target bcm_${M_NAME})
  if(NOT M_SOURCES)
    # A module whose code has not landed yet: headers only, so that the
    # package and its components already have their final shape.
    add_library(${target} INTERFACE)
    add_library(bcm::${M_NAME} ALIAS ${target})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${M_NAME})
    target_include_directories(${target}
      INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} INTERFACE ${M_PUBLIC_DEPS})
    install(TARGETS ${target} EXPORT bcmTargets)
    return()
  endif()
  add_library(${target} ${M_SOURCES})
  add_library(bcm::${M_NAME} ALIAS ${target})
  # VERSION and SOVERSION (cmake/BcmVersion.cmake): libbcm_<name>.so.0.1.0,
  # its SONAME link .so.0.1 and the .so development link.
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${M_NAME}
                                             OUTPUT_NAME bcm_${M_NAME}
                                             VERSION ${PROJECT_VERSION}
                                             SOVERSION ${BCM_SOVERSION})
  target_include_directories(${target}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${target} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  target_compile_features(${target} PUBLIC cxx_std_17)
  bcm_set_warnings(${target})
  install(TARGETS ${target} EXPORT bcmTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# bcm_add_executable(name SOURCES ... DEPS ...)
function(bcm_add_executable name)
  cmake_parse_arguments(E "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${E_SOURCES})
  target_link_libraries(${name} PRIVATE ${E_DEPS})
  bcm_set_warnings(${name})
endfunction()

# bcm_add_test(module name SOURCES ... [DEPS ...]): a gtest executable
# <module>_<name>_test whose tests ctest lists with the module as label.
function(bcm_add_test module name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  set(target ${module}_${name}_test)
  add_executable(${target} ${T_SOURCES})
  target_link_libraries(${target} PRIVATE ${T_DEPS} bcm_testing GTest::gtest GTest::gtest_main)
  bcm_set_warnings(${target})
  gtest_discover_tests(${target}
    TEST_PREFIX "${module}."
    PROPERTIES LABELS ${module} ENVIRONMENT "BCM_SHARED_DIR=${BCM_SHARED_DIR}"
    DISCOVERY_TIMEOUT 60)
endfunction()
