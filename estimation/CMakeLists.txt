bcm_add_module(NAME estimation
  SOURCES
    src/internal/marginalization.cc
    src/internal/normal_equations.cc
    src/log/laser_scan.cc
    src/log/log.cc
    src/log/sensor_setup.cc
    src/people/assignment.cc
    src/people/dynamic_people_detector.cc
    src/people/kalman_tracker.cc
    src/people/people_detector.cc
    src/people/person_detection.cc
    src/people/track_manager.cc
    src/slam/branch_and_bound.cc
    src/slam/correlative_search.cc
    src/slam/laser_slam.cc
    src/slam/likelihood_field.cc
    src/slam/match_covariance.cc
    src/slam/occupancy_grid.cc
    src/slam/online_mapper.cc
    src/slam/pose_graph.cc
    src/slam/ros_map.cc
    src/slam/scan_matcher.cc
    src/slam/relocalizer.cc
    src/slam/scan_refinement.cc
    src/slam/slam_map.cc
    src/slammot/slammot.cc
    src/slammot/slammot_smoother.cc
  PUBLIC_DEPS bcm::perception Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres $<BUILD_INTERFACE:bcm_core_strict_json>
               $<BUILD_INTERFACE:bcm_core_binary_io>)
target_include_directories(bcm_estimation PRIVATE ${BCM_CAMD_INCLUDE_DIR})
target_link_libraries(bcm_estimation PRIVATE ${BCM_CAMD_LIBRARY})
