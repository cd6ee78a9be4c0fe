bcm_add_module(NAME simulation
  SOURCES
    src/body_model.cc
    src/body_training.cc
    src/camera_model.cc
    src/crowd_scenario.cc
    src/eth_ucy_reader.cc
    src/geometry.cc
    src/laser_model.cc
    src/render.cc
    src/robot.cc
    src/scenario.cc
    src/simulator.cc
    src/skeleton_dataset.cc
    src/visitor.cc
    src/world.cc
  PUBLIC_DEPS bcm::estimation bcm::perception bcm::core Eigen3::Eigen
  PRIVATE_DEPS $<BUILD_INTERFACE:bcm_core_strict_json>)
