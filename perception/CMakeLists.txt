bcm_add_module(NAME perception
  SOURCES
    src/behavior.cc
    src/skeleton.cc
    src/body/body_classifier.cc
    src/body/body_gru_dhn_inference.cc
    src/body/body_layers.cc
    src/body/body_network.cc
    src/body/body_trainer.cc
    src/body/body_window.cc
    src/hand/fuzzy_measure.cc
    src/hand/hand_behavior_library.cc
    src/hand/hand_similarity.cc
    src/hand/lma_features.cc
    src/pose/keypoint_layout.cc
    src/pose/network.cc
    src/pose/openpose_json.cc
    src/pose/paf_decoder.cc
    src/pose/paf_render.cc
    src/pose/pose_maps.cc
    src/pose/skeleton_drawing.cc
    src/pose/video_reader.cc
  PUBLIC_DEPS bcm::core Eigen3::Eigen
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
