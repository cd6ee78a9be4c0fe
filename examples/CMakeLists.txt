# Examples arrive with the tour guide (issue 9).
add_subdirectory(policy_example)
