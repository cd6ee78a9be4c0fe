# Core tests: bcm_add_test(core <name> SOURCES <name>_test.cc DEPS bcm::core)
bcm_add_test(core line_reader SOURCES line_reader_test.cc DEPS bcm::core ZLIB::ZLIB)
bcm_add_test(core image SOURCES image_test.cc DEPS bcm::core PNG::PNG)
bcm_add_test(core option_check SOURCES option_check_test.cc DEPS bcm::core)
