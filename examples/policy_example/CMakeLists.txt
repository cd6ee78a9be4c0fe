# The 20-line example of the policy API (policy/include/bcm/policy/policy.h).
bcm_add_executable(policy_example SOURCES main.cc DEPS bcm::policy)
set_target_properties(policy_example PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
