# Google Benchmark programs (BCM_BUILD_BENCHMARKS): one executable per file,
# run by hand; the figures go to docs/. They read the shared data through
# bcm_testing (SharedDir, $BCM_SHARED_DIR).
find_package(benchmark REQUIRED)

add_executable(pose_benchmark pose_benchmark.cc)
target_link_libraries(pose_benchmark PRIVATE bcm::perception bcm_testing benchmark::benchmark_main)
bcm_set_warnings(pose_benchmark)

add_executable(hand_benchmark hand_benchmark.cc)
target_link_libraries(hand_benchmark PRIVATE bcm::evaluation bcm::perception bcm_testing benchmark::benchmark_main)
bcm_set_warnings(hand_benchmark)

add_executable(body_benchmark body_benchmark.cc)
target_link_libraries(body_benchmark PRIVATE bcm::evaluation bcm::perception bcm_testing benchmark::benchmark_main)
bcm_set_warnings(body_benchmark)

add_executable(cognitive_map_benchmark cognitive_map_benchmark.cc)
target_link_libraries(cognitive_map_benchmark PRIVATE bcm::cognition benchmark::benchmark_main)
bcm_set_warnings(cognitive_map_benchmark)

add_executable(body_training_benchmark body_training_benchmark.cc)
target_link_libraries(body_training_benchmark PRIVATE bcm::simulation benchmark::benchmark_main)
bcm_set_warnings(body_training_benchmark)

add_executable(slammot_smoother_benchmark slammot_smoother_benchmark.cc)
target_link_libraries(slammot_smoother_benchmark PRIVATE bcm::estimation benchmark::benchmark_main)
bcm_set_warnings(slammot_smoother_benchmark)

add_executable(kalman_tracker_benchmark kalman_tracker_benchmark.cc)
target_link_libraries(kalman_tracker_benchmark PRIVATE bcm::estimation benchmark::benchmark_main)
bcm_set_warnings(kalman_tracker_benchmark)

add_executable(people_detector_benchmark people_detector_benchmark.cc)
target_link_libraries(people_detector_benchmark PRIVATE bcm::evaluation bcm::estimation bcm_testing benchmark::benchmark_main)
bcm_set_warnings(people_detector_benchmark)

add_executable(policy_benchmark policy_benchmark.cc)
target_link_libraries(policy_benchmark PRIVATE bcm::policy benchmark::benchmark_main)
bcm_set_warnings(policy_benchmark)

add_executable(online_mapper_benchmark online_mapper_benchmark.cc)
target_link_libraries(online_mapper_benchmark PRIVATE bcm::simulation bcm_testing benchmark::benchmark_main)
bcm_set_warnings(online_mapper_benchmark)

add_executable(slam_benchmark slam_benchmark.cc)
target_link_libraries(slam_benchmark PRIVATE bcm::evaluation bcm::estimation bcm_testing benchmark::benchmark_main)
bcm_set_warnings(slam_benchmark)

add_executable(pipeline_image_benchmark pipeline_image_benchmark.cc)
target_link_libraries(pipeline_image_benchmark PRIVATE bcm::pipeline bcm::simulation bcm_testing benchmark::benchmark_main)
bcm_set_warnings(pipeline_image_benchmark)

add_executable(pipeline_smoothing_benchmark pipeline_smoothing_benchmark.cc)
target_link_libraries(pipeline_smoothing_benchmark PRIVATE bcm::pipeline bcm::simulation bcm_testing benchmark::benchmark_main)
bcm_set_warnings(pipeline_smoothing_benchmark)
