# The version of the build: bcm/core/version.h and the library's
# bcm::Version(), from project(VERSION), and the shared libraries' ABI version.

# SOVERSION: while the major version is 0 the ABI may change between minor
# versions, so the SONAME carries MAJOR.MINOR (libbcm_core.so.0.1); from 1.0
# on, MAJOR alone. bcmConfigVersion.cmake asks for the same minor
# (SameMinorVersion, cmake/BcmPackage.cmake).
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(BCM_SOVERSION "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
else()
  set(BCM_SOVERSION "${PROJECT_VERSION_MAJOR}")
endif()

# `git describe` at configure time when the source tree is a git checkout
# (a tarball has no .git and configures with an empty description). It is
# not refreshed by later commits until CMake runs again.
set(BCM_GIT_DESCRIBE "")
if(EXISTS "${PROJECT_SOURCE_DIR}/.git")
  find_package(Git QUIET)
  if(GIT_FOUND)
    execute_process(COMMAND "${GIT_EXECUTABLE}" describe --tags --always --dirty
                    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                    OUTPUT_VARIABLE _bcm_describe
                    OUTPUT_STRIP_TRAILING_WHITESPACE
                    RESULT_VARIABLE _bcm_describe_result
                    ERROR_QUIET)
    if(_bcm_describe_result EQUAL 0)
      set(BCM_GIT_DESCRIBE "${_bcm_describe}")
    endif()
  endif()
endif()
message(STATUS "bcm ${PROJECT_VERSION} (SOVERSION ${BCM_SOVERSION}, git '${BCM_GIT_DESCRIBE}')")
