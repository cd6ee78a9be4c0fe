# The tools' own helpers: the data file search of `bcm pose` (tools/data_path.h).
bcm_add_test(tools data_path SOURCES data_path_test.cc DEPS bcm_tool_data)
