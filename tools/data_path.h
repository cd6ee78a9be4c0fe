// Where the installed or built `bcm` tools find the data files they use but
// do not take as input (the pose network of `bcm pose`): a fixed list of
// places searched in order, and, when the file is in none of them, an
// InputError that lists every place looked at (docs/install.md).
//
//   const std::vector<DataPlace> places = DataPlaces(kPoseModelFile, DataEnvFromProcess());
//   const std::string model = FindDataFile(places, "pose", "pose model", "--model");
#ifndef BCM_TOOLS_DATA_PATH_H_
#define BCM_TOOLS_DATA_PATH_H_

#include <string>
#include <vector>

namespace bcm::tools {

// The shared pose network, relative to a data folder.
inline constexpr const char* kPoseModelFile =
    "models/pose/mobilenet_v2_small_graph_opt_opencv_368x432.pb";

// What the search depends on, gathered once (DataEnvFromProcess) so that the
// search itself is a pure function a test can drive.
struct DataEnv {
  std::string data_dir;           // $BCM_DATA_DIR; "" when unset
  std::string install_data_dir;   // <prefix>/share/bcm beside the running binary; "" if unknown
  std::string shared_dir;         // $BCM_SHARED_DIR; "" when unset
  bool build_tree_run = false;    // the binary runs from the build tree's bin/
  std::string source_shared_dir;  // BCM_SHARED_DIR at configure time (the source tree's ../shared)
};

// One place a data file is looked for.
struct DataPlace {
  std::string source;  // e.g. "$BCM_DATA_DIR", "the install"
  std::string path;    // the file there; "" when the source is not set
};

// The places `relative` is looked for, in order:
//   1. $BCM_DATA_DIR/<relative>
//   2. <prefix>/share/bcm/<relative>, <prefix> the install the binary is in
//   3. $BCM_SHARED_DIR/<relative>
//   4. <configured BCM_SHARED_DIR>/<relative>, for a binary in the build tree only
// An unset variable stays in the list with an empty path, so that an error
// can say it was not set.
std::vector<DataPlace> DataPlaces(const std::string& relative, const DataEnv& env);

// The first place whose path is a regular file. Otherwise throws InputError
// "<context>: no <what> found; looked in, in order:" then one line per place
// ("not set", or the path and "missing" / "not a file"), and how to give it
// (`flag`, or the file put at one of the paths).
std::string FindDataFile(const std::vector<DataPlace>& places,
                         const std::string& context,
                         const std::string& what,
                         const std::string& flag);

// The environment of this process: the variables, the running binary's
// folder (/proc/self/exe) and the paths CMake configured.
DataEnv DataEnvFromProcess();

}  // namespace bcm::tools

#endif  // BCM_TOOLS_DATA_PATH_H_
