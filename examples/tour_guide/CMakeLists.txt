# The tour guide: the whole pipeline on the simulated exhibition (docs/tour-guide.md).
bcm_add_executable(tour_guide SOURCES main.cc
                   DEPS bcm::pipeline bcm::simulation CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(tour_guide PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
