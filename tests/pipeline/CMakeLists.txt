# Pipeline tests: bcm_add_test(pipeline <name> SOURCES <name>_test.cc DEPS bcm::pipeline ...)
bcm_add_test(pipeline track_behavior SOURCES track_behavior_test.cc DEPS bcm::pipeline bcm::simulation)
# The simulator makes the logs here; the pipeline itself never links it
# (dependencies test below).
bcm_add_test(pipeline pipeline SOURCES pipeline_test.cc DEPS bcm::pipeline bcm::simulation)
bcm_add_test(pipeline pipeline_state SOURCES pipeline_state_test.cc DEPS bcm::pipeline bcm::simulation)
# bcm::pipeline does not depend on bcm::simulation: neither its shared
# library nor any of its files.
add_test(NAME pipeline.DoesNotDependOnTheSimulator
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:bcm_pipeline>
          -DSOURCES=${PROJECT_SOURCE_DIR}/pipeline
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_simulation.cmake)
set_tests_properties(pipeline.DoesNotDependOnTheSimulator PROPERTIES LABELS pipeline)
# The real pose network on the shared photos through Pipeline::AddImage.
bcm_add_test(pipeline pipeline_images SOURCES pipeline_images_test.cc DEPS bcm::pipeline bcm::simulation)
# The options file (JSON) read and written, and the tour guide's example file.
bcm_add_test(pipeline options_file SOURCES options_file_test.cc DEPS bcm::pipeline)
target_compile_definitions(pipeline_options_file_test PRIVATE
  BCM_EXAMPLE_OPTIONS="${PROJECT_SOURCE_DIR}/examples/tour_guide/options.json")
target_include_directories(pipeline_options_file_test PRIVATE ${PROJECT_SOURCE_DIR}/pipeline/src)
