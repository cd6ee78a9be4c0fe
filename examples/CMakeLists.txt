# The examples: the tour guide and the policy example.
add_subdirectory(policy_example)
add_subdirectory(tour_guide)
