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
  DEPS bcm::bcm CLI11::CLI11 nlohmann_json::nlohmann_json)
# `bcm pose` finds the shared pose model here unless $BCM_SHARED_DIR is set.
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
