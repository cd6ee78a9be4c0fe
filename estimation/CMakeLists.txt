bcm_add_module(NAME estimation
  SOURCES
    src/assignment.cc
    src/carmen_reader.cc
    src/person_detection.cc
    src/laser_scan.cc
    src/laser_slam.cc
    src/leg_tracker_reader.cc
    src/likelihood_field.cc
    src/log.cc
    src/marginalization.cc
    src/mot_evaluation.cc
    src/normal_equations.cc
    src/occupancy_grid.cc
    src/people_detector.cc
    src/online_mapper.cc
    src/pose_graph.cc
    src/relations_reader.cc
    src/scan_matcher.cc
    src/slam_evaluation.cc
    src/slammot.cc
    src/slammot_smoother.cc
    src/trajectory_io.cc
    src/track_csv.cc
    src/track_manager.cc
    src/kalman_tracker.cc
  PUBLIC_DEPS bcm::perception Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres nlohmann_json::nlohmann_json)
target_include_directories(bcm_estimation PRIVATE ${BCM_CAMD_INCLUDE_DIR})
target_link_libraries(bcm_estimation PRIVATE ${BCM_CAMD_LIBRARY})
