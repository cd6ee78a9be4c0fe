cmake_minimum_required(VERSION 3.22)
project(bcm VERSION 0.1.0 LANGUAGES CXX)

# bcm: a behavior cognitive map for service robots. See README.md and
# docs/architecture.md. Modules form a DAG enforced by the linker:
#   core -> perception -> estimation -> cognition -> policy -> pipeline
# simulation sits on estimation and perception; evaluation (dataset readers
# and metrics) on all of them; tools, examples and tests on top.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build the bcm modules as shared libraries" ON)
option(BCM_BUILD_TESTS "Build the unit and integration tests" ON)
option(BCM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(BCM_BUILD_TOOLS "Build the bcm command line and the examples" ON)
option(BCM_WERROR "Treat compiler warnings as errors" OFF)
option(BCM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(BCM_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared"
    CACHE PATH "The shared/ folder with the real data sets (read in place)")

find_program(BCM_CCACHE ccache)
if(BCM_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${BCM_CCACHE}")
endif()

include(GNUInstallDirs)
# Installed libraries and tools find each other relative to themselves, so
# an installed tree works wherever it is put (a module's own dependencies,
# e.g. estimation -> core, are looked up through its RUNPATH).
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
include(cmake/BcmVersion.cmake)
include(cmake/BcmHelpers.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
# Debian's CeresConfig imports the static libceres.a, which then sits inside
# libbcm_estimation.so; under AddressSanitizer, ceres::Covariance freed memory
# it had not allocated through the sanitizer's malloc in that set-up. The
# shared libceres.so of the same package is used instead when it is there.
option(BCM_CERES_SHARED "link the shared libceres.so when Debian's config imports the static one" ON)
if(BCM_CERES_SHARED AND TARGET Ceres::ceres)
  get_target_property(_bcm_ceres_location Ceres::ceres IMPORTED_LOCATION_RELEASE)
  if(_bcm_ceres_location MATCHES "\\.a$")
    string(REGEX REPLACE "\\.a$" ".so" _bcm_ceres_shared "${_bcm_ceres_location}")
    if(EXISTS "${_bcm_ceres_shared}")
      foreach(_config "" _RELEASE _DEBUG _RELWITHDEBINFO _MINSIZEREL)
        set_property(TARGET Ceres::ceres PROPERTY IMPORTED_LOCATION${_config} "${_bcm_ceres_shared}")
      endforeach()
      message(STATUS "Ceres: linking the shared ${_bcm_ceres_shared}")
    endif()
  endif()
endif()
# CAMD (SuiteSparse, which libceres-dev brings): the constrained ordering of
# the SLAMMOT window solver (estimation/src/internal/normal_equations.cc).
find_path(BCM_CAMD_INCLUDE_DIR camd.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(BCM_CAMD_LIBRARY camd REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn videoio)
find_package(fcl 0.7 REQUIRED)

add_subdirectory(core)
add_subdirectory(perception)
add_subdirectory(estimation)
add_subdirectory(cognition)
add_subdirectory(policy)
add_subdirectory(pipeline)
add_subdirectory(simulation)
add_subdirectory(evaluation)

add_library(bcm_all INTERFACE)
add_library(bcm::bcm ALIAS bcm_all)
set_target_properties(bcm_all PROPERTIES EXPORT_NAME bcm)
target_link_libraries(bcm_all INTERFACE bcm_core bcm_perception bcm_estimation
                                    bcm_cognition bcm_policy bcm_pipeline bcm_simulation
                                    bcm_evaluation)

if(BCM_BUILD_TOOLS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(tools)
  add_subdirectory(examples)
endif()

if(BCM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

include(cmake/BcmPackage.cmake)
