// The options file's check of itself, for its tests (not installed).
#ifndef BCM_PIPELINE_OPTIONS_FILE_INTERNAL_H_
#define BCM_PIPELINE_OPTIONS_FILE_INTERNAL_H_

#include <string>
#include <vector>

namespace bcm::pipeline::internal {

// The bytes of Pipeline::Options and of every struct it nests that no
// field list of options_file.cc covers, one message per gap ("slammot.slam:
// bytes 560 to 616 before 'graph' are in no field list"): a field added to
// a struct and not to its list. Empty when the lists cover the structs.
// A bool added into the padding after another small field is not seen.
std::vector<std::string> OptionFieldGaps();

}  // namespace bcm::pipeline::internal

#endif  // BCM_PIPELINE_OPTIONS_FILE_INTERNAL_H_
