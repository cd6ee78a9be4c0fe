// The pipeline's options in a file: Pipeline::Options, every stage's
// options nested as in the structs, as one JSON object (docs/pipeline.md,
// "The options file").
//
//   {
//     "slammot": {"tracking": {"confirm_hits": 5}, "initial_pose": [1, 2, 0]},
//     "map": {"origin_x_m": -1, "width_m": 12},
//     "decision_period_s": 0.5,
//     "tour_path_m": [[1, 1], [8, 1], [8, 5]]
//   }
//
//   Pipeline::Options o = LoadPipelineOptions("robot.json", built_in);
//   WritePipelineOptions("run/options.json", o);  // what the run used
//
// A file lists only what it changes: every field it does not name keeps the
// value of `base`. Keys are the fields' names, nested structs are objects,
// enums are their names (strings; "mode": "batch"), Eigen vectors and
// Pose2 are arrays ([x, y], [x, y, theta]), std::array<double, N> an array
// of N numbers, an std::optional is null or absent when unset (an optional
// struct given as an object starts from that struct's defaults when base
// has it unset). The few fields that may be +infinity
// (cognitive map and response half lives, the smoother's window and Huber
// width, the image rate) take the string "inf"; no other field takes a
// non-finite value.
//
// Refused, with nothing returned (ParseError naming the file, the 1-based
// line, the dotted field path as in the file, e.g.
// "slammot.tracking.confirm_hits" or "tour_path_m[2][0]", the value and the
// rule): a text that is not JSON, a repeated key, a key that is no field at
// that level (the known ones listed), a value of the wrong type, a
// non-finite or out-of-range number, an enum name not among the enum's
// (listed), and, last, options that Pipeline::Options::IsValid refuses (its
// message; line 0, the options as a whole). IoError when the file cannot be
// opened or read.
//
// Left out: slammot.kalman.manager (Slammot replaces it with
// slammot.tracking, so a value there would have no effect; the key is
// refused as unknown). Every other field of Pipeline::Options and of the
// structs it nests is read and written (333 values, 351 with `image` set);
// a field added to one of the structs must be added to its field list in
// options_file.cc (test OptionsFile.TheFieldListsCoverTheStructs).
#ifndef BCM_PIPELINE_OPTIONS_FILE_H_
#define BCM_PIPELINE_OPTIONS_FILE_H_

#include <string>

#include "bcm/pipeline/pipeline.h"

namespace bcm::pipeline {

// `base` with the file's values applied (see the header comment).
Pipeline::Options LoadPipelineOptions(const std::string& path, const Pipeline::Options& base = {});

// The same, for a JSON text; `source` names it in the messages.
Pipeline::Options ParsePipelineOptions(const std::string& json_text,
                                       const std::string& source,
                                       const Pipeline::Options& base = {});

// Every field, in the structs' order, indented by 2, ending with a newline;
// numbers in the shortest form that reads back to the same double, so that
// loading the text and writing it again gives the same bytes.
std::string PipelineOptionsToJson(const Pipeline::Options& options);

// PipelineOptionsToJson written to `path` atomically (bcm::WriteFileAtomically:
// the old file or the whole new one, never a part). IoError on failure.
void WritePipelineOptions(const std::string& path, const Pipeline::Options& options);

}  // namespace bcm::pipeline

#endif  // BCM_PIPELINE_OPTIONS_FILE_H_
