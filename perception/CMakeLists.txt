bcm_add_module(NAME perception
  SOURCES
    src/behavior.cc
    src/keypoint_layout.cc
    src/network.cc
    src/openpose_json.cc
    src/paf_decoder.cc
    src/paf_render.cc
    src/pose_maps.cc
    src/skeleton_drawing.cc
    src/video_reader.cc
    src/fuzzy_measure.cc
    src/hand_behavior_library.cc
    src/hand_evaluation.cc
    src/hand_reference_classifiers.cc
    src/hand_similarity.cc
    src/lma_features.cc
    src/skeleton.cc
    src/skeleton3d.cc
    src/utkinect_reader.cc
    src/msr_action3d_reader.cc
    src/kinect_projection.cc
    src/body_layers.cc
    src/body_window.cc
    src/body_network.cc
    src/body_trainer.cc
    src/body_classifier.cc
    src/body_gru_dhn_inference.cc
    src/body_evaluation.cc
  PUBLIC_DEPS bcm::core Eigen3::Eigen
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
