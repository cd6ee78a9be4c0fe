# Examples arrive with the tour guide (issue 9).
add_subdirectory(policy_example)
add_subdirectory(tour_guide)
