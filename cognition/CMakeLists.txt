bcm_add_module(NAME cognition
  SOURCES
    src/beta_distribution.cc
    src/cognitive_map.cc
    src/cognitive_map_io.cc
    src/map_render.cc
    src/response_accumulator.cc
  PUBLIC_DEPS bcm::perception
  PRIVATE_DEPS $<BUILD_INTERFACE:bcm_core_binary_io>)
