# Integration tests: the bcm tool and the modules together on the real data.
# Hand behavior identification on MSR Action3D (docs/hand-behavior.md).
bcm_add_test(integration hand_msr SOURCES hand_msr_test.cc DEPS bcm::evaluation bcm::perception)
# LaserSlam on the full Intel log against the relations (docs/slam.md).
bcm_add_test(integration slam_intel SOURCES slam_intel_test.cc DEPS bcm::evaluation bcm::estimation)
# PeopleDetector on the real leg_tracker scans: leg recall / precision (docs/people-detection.md).
bcm_add_test(integration people_detector_leg_tracker SOURCES people_detector_leg_tracker_test.cc DEPS bcm::evaluation bcm::estimation)
# SLAMMOT end to end on the simulated exhibition (slammot.h, docs/slammot.md).
bcm_add_test(integration slammot SOURCES slammot_test.cc DEPS bcm::evaluation bcm::estimation bcm::simulation)
# SLAMMOT on the laser SLAM's pose graph: bcm slam's robot without people, rows placed by the graph.
bcm_add_test(integration slammot_pose_graph SOURCES slammot_pose_graph_test.cc DEPS bcm::evaluation bcm::estimation bcm::simulation)
if(TARGET bcm_tool)
  # `bcm slam` / `bcm eval slam` on the head of the Intel log.
  bcm_add_test(integration slam_cli SOURCES slam_cli_test.cc DEPS nlohmann_json::nlohmann_json)
  target_compile_definitions(integration_slam_cli_test PRIVATE BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
  add_dependencies(integration_slam_cli_test bcm_tool)
  # `bcm pose` on the shared network and photos; the test writes its video
  # with OpenCV.
  bcm_add_test(integration pose_cli SOURCES pose_cli_test.cc DEPS bcm::perception ${OpenCV_LIBS})
  target_compile_definitions(integration_pose_cli_test PRIVATE BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
  add_dependencies(integration_pose_cli_test bcm_tool)
  # `bcm hand eval` on MSR Action3D: JSON figures and bad-usage exit codes.
  bcm_add_test(integration hand_cli SOURCES hand_cli_test.cc DEPS nlohmann_json::nlohmann_json)
  target_compile_definitions(integration_hand_cli_test PRIVATE BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
  add_dependencies(integration_hand_cli_test bcm_tool)
  # `bcm body train` / `bcm body eval` on UTKinect: JSON figures, curve, bad usage.
  bcm_add_test(integration body_cli SOURCES body_cli_test.cc DEPS nlohmann_json::nlohmann_json)
  target_compile_definitions(integration_body_cli_test PRIVATE BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
  add_dependencies(integration_body_cli_test bcm_tool)
  # `bcm eval mot` on two small CSVs: JSON values by hand, bad input (docs/mot-evaluation.md).
  bcm_add_test(integration mot_cli SOURCES mot_cli_test.cc DEPS bcm::evaluation bcm::simulation nlohmann_json::nlohmann_json)
  target_compile_definitions(integration_mot_cli_test PRIVATE BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
  add_dependencies(integration_mot_cli_test bcm_tool)
  # `bcm smooth` on a short simulated log, and bad input (docs/slammot.md).
  bcm_add_test(integration smooth_cli SOURCES smooth_cli_test.cc DEPS bcm::core bcm::evaluation nlohmann_json::nlohmann_json)
  target_compile_definitions(integration_smooth_cli_test PRIVATE BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
  add_dependencies(integration_smooth_cli_test bcm_tool)
  # `bcm map eval | query | render`: the exhibition experiment (30 simulated
  # minutes, seed 1), a query and a render of its map (docs/cognitive-map.md).
  bcm_add_test(integration map_cli SOURCES map_cli_test.cc DEPS bcm::evaluation bcm::core nlohmann_json::nlohmann_json)
  target_compile_definitions(integration_map_cli_test PRIVATE BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
  add_dependencies(integration_map_cli_test bcm_tool)
endif()
if(TARGET tour_guide)
  # The tour guide end to end, short: 10 learning minutes (the map learns
  # a place is empty only from what the camera sees: 2 minutes left the tour
  # path's cells unproven), 70 s of use with the builtin obstruction
  # (examples/tour_guide, docs/tour-guide.md).
  bcm_add_test(integration tour_guide SOURCES tour_guide_test.cc DEPS nlohmann_json::nlohmann_json)
  target_compile_definitions(integration_tour_guide_test PRIVATE
    BCM_TOUR_GUIDE_PATH="$<TARGET_FILE:tour_guide>"
    TOUR_GUIDE_TEST_ARGS="--learn-minutes 10 --use-seconds 70"
    BCM_TOUR_GUIDE_OPTIONS="${PROJECT_SOURCE_DIR}/examples/tour_guide/options.json")
  add_dependencies(integration_tour_guide_test tour_guide)
  if(TARGET bcm_tool)
    # --log runs on a log `bcm simulate` writes.
    target_compile_definitions(integration_tour_guide_test PRIVATE BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
    add_dependencies(integration_tour_guide_test bcm_tool)
  endif()
endif()
if(TARGET robot_loop AND TARGET bcm_tool)
  # examples/robot_loop on a short simulated log with a model of
  # `bcm body train --simulated`, and that command's own checks.
  bcm_add_test(integration robot_loop SOURCES robot_loop_test.cc DEPS bcm::perception)
  target_compile_definitions(integration_robot_loop_test PRIVATE
    BCM_ROBOT_LOOP_PATH="$<TARGET_FILE:robot_loop>" BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>")
  add_dependencies(integration_robot_loop_test robot_loop bcm_tool)
endif()
if(TARGET tour_guide AND TARGET bcm_tool)
  # `bcm --version` and `tour_guide --version`: the project(VERSION).
  bcm_add_test(integration version_cli SOURCES version_cli_test.cc DEPS bcm::core)
  target_compile_definitions(integration_version_cli_test PRIVATE
    BCM_TOOL_PATH="$<TARGET_FILE:bcm_tool>" BCM_TOUR_GUIDE_PATH="$<TARGET_FILE:tour_guide>"
    BCM_EXPECTED_VERSION="${PROJECT_VERSION}")
  add_dependencies(integration_version_cli_test bcm_tool tour_guide)
endif()
