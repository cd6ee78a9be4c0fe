# robot_loop: the pipeline on a recorded log, as robot control code runs it.
# Built in the tree, and on its own against an installed bcm (CI does):
#   cmake -S examples/robot_loop -B build-robot-loop -DCMAKE_PREFIX_PATH=/path/to/bcm/install
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.22)
  project(bcm_robot_loop LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  find_package(bcm 0.1 REQUIRED COMPONENTS pipeline)
  add_executable(robot_loop main.cc)
  target_link_libraries(robot_loop PRIVATE bcm::pipeline)
else()
  bcm_add_executable(robot_loop SOURCES main.cc DEPS bcm::pipeline)
  set_target_properties(robot_loop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
