# Policy tests: bcm_add_test(policy <name> SOURCES <name>_test.cc DEPS bcm::policy)
bcm_add_test(policy geometry SOURCES geometry_test.cc DEPS bcm::policy)
bcm_add_test(policy policy SOURCES policy_test.cc DEPS bcm::policy)
bcm_add_test(policy exhibition SOURCES exhibition_test.cc DEPS bcm::policy bcm::simulation)
