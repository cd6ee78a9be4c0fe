# The data files the tools look for (the pose network): the search order
# and its error (tools/data_path.h); a library of its own for its unit test.
file(RELATIVE_PATH BCM_INSTALL_DATA_FROM_BINDIR "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/bcm")
add_library(bcm_tool_data STATIC data_path.cc)
target_include_directories(bcm_tool_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(bcm_tool_data PRIVATE
  BCM_INSTALL_DATA_FROM_BINDIR="${BCM_INSTALL_DATA_FROM_BINDIR}"
  BCM_BUILD_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  BCM_SHARED_DIR_DEFAULT="${BCM_SHARED_DIR}")
target_link_libraries(bcm_tool_data PUBLIC bcm::core)
bcm_set_warnings(bcm_tool_data)

bcm_add_executable(bcm_tool
  SOURCES
    main.cc
    slam_command.cc
    simulate_command.cc
    hand_command.cc
    pose_command.cc
    body_command.cc
    mot_command.cc
    relocalization_command.cc
    smooth_command.cc
    map_command.cc
  DEPS bcm::bcm bcm_tool_data CLI11::CLI11 nlohmann_json::nlohmann_json)
# `bcm hand eval` reads MSR Action3D here unless $BCM_SHARED_DIR is set.
target_compile_definitions(bcm_tool PRIVATE BCM_SHARED_DIR_DEFAULT="${BCM_SHARED_DIR}")
set_target_properties(bcm_tool PROPERTIES OUTPUT_NAME bcm RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS bcm_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Body behavior experiment on UTKinect (docs/body-behavior.md).
bcm_add_executable(bcm_body_experiment
  SOURCES body_experiment.cc
  DEPS bcm::evaluation CLI11::CLI11)
set_target_properties(bcm_body_experiment PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# --simulated: the simulated 3-class data set (bcm/simulation/skeleton_dataset.h).
target_link_libraries(bcm_body_experiment PRIVATE bcm::simulation)

# The pose network `bcm pose` uses by default, installed as
# <prefix>/share/bcm/models/pose/ with a note of its origin and licence
# (Apache-2.0, 2 MB) when the shared folder holds it at configure time.
option(BCM_INSTALL_POSE_MODEL "install the shared pose network into share/bcm" ON)
set(BCM_POSE_MODEL "${BCM_SHARED_DIR}/models/pose/mobilenet_v2_small_graph_opt_opencv_368x432.pb")
if(BCM_INSTALL_POSE_MODEL AND EXISTS "${BCM_POSE_MODEL}")
  install(FILES "${BCM_POSE_MODEL}" DESTINATION ${CMAKE_INSTALL_DATADIR}/bcm/models/pose)
  install(FILES pose_model_README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/bcm/models/pose
          RENAME README.md)
elseif(BCM_INSTALL_POSE_MODEL)
  message(STATUS "bcm: no ${BCM_POSE_MODEL}: the install holds no pose network (docs/install.md)")
endif()
