# The examples: the tour guide, the robot loop and the policy example.
add_subdirectory(policy_example)
add_subdirectory(robot_loop)
add_subdirectory(tour_guide)
