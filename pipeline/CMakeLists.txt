# The online pipeline from sensor data to robot commands. It sits on every
# stage module and never on simulation (a robot has no simulator).
bcm_add_module(NAME pipeline
  SOURCES
    src/image_skeletons.cc
    src/options_file.cc
    src/pipeline.cc
    src/pipeline_state.cc
    src/track_behavior.cc
  PUBLIC_DEPS bcm::policy bcm::cognition bcm::estimation bcm::perception
  PRIVATE_DEPS $<BUILD_INTERFACE:bcm_core_strict_json>)
