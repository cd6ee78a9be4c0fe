# Dataset readers and metrics: used by tools, tests and benchmarks, never by
# the runtime modules (docs/architecture.md).
bcm_add_module(NAME evaluation
  SOURCES
    src/body/body_evaluation.cc
    src/datasets/carmen_reader.cc
    src/datasets/kinect_projection.cc
    src/datasets/leg_tracker_reader.cc
    src/datasets/log_formats.cc
    src/datasets/msr_action3d_reader.cc
    src/datasets/relations_reader.cc
    src/datasets/skeleton3d.cc
    src/datasets/utkinect_reader.cc
    src/hand/hand_evaluation.cc
    src/hand/hand_reference_classifiers.cc
    src/map/map_experiment.cc
    src/mot/clear_mot.cc
    src/mot/hota.cc
    src/mot/identity_metrics.cc
    src/mot/mot_evaluation.cc
    src/mot/track_csv.cc
    src/slam/slam_evaluation.cc
    src/slam/trajectory_io.cc
  PUBLIC_DEPS bcm::estimation bcm::perception bcm::cognition Eigen3::Eigen
  PRIVATE_DEPS bcm::simulation nlohmann_json::nlohmann_json)
