# bcm/core/version.h and bcm::Version() from project(VERSION) (cmake/BcmVersion.cmake).
configure_file(version/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/bcm/core/version.h @ONLY)
configure_file(version/version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)

bcm_add_module(NAME core
  SOURCES
    ${CMAKE_CURRENT_BINARY_DIR}/version.cc
    src/binary_io.cc
    src/error.cc
    src/image.cc
    src/line_reader.cc
    src/png_io.cc
    src/progress.cc
    src/strict_json.cc
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS ZLIB::ZLIB PNG::PNG nlohmann_json::nlohmann_json)
target_include_directories(bcm_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/internal
                                   PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/bcm/core/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bcm/core)

# The library's private strict JSON reader (internal/bcm/core/strict_json.h,
# compiled into bcm_core): for the modules that read JSON formats; not
# installed, so nlohmann stays out of the public headers.
add_library(bcm_core_strict_json INTERFACE)
target_include_directories(bcm_core_strict_json INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_link_libraries(bcm_core_strict_json INTERFACE bcm_core nlohmann_json::nlohmann_json)

# The library's private binary encoding and file envelope
# (internal/bcm/core/binary_io.h, compiled into bcm_core): for the modules
# that read and write binary formats (the cognitive map, the saved SLAM map);
# not installed.
add_library(bcm_core_binary_io INTERFACE)
target_include_directories(bcm_core_binary_io INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_link_libraries(bcm_core_binary_io INTERFACE bcm_core)
