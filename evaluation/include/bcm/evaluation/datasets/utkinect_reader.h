// Reader of the UTKinect-Action3D data set (Xia, Chen, Aggarwal, CVPRW
// 2012): the Kinect v1 skeletons `joints_sXX_eYY.txt` and the action labels
// `actionLabel.txt` of a folder, selected by subject. Body behavior
// trains and evaluates on it: protocol body-3 uses the sitDown, standUp
// and pickUp intervals, all-10 every labelled action.
//
// Pipeline: files -> UtkinectDataset (here) -> ResampleSkeleton3D and
// KinectProjector (kinect_projection.h) -> 2D windows -> body behavior.
//
// Joint files: one line per frame, `frame_id` then 20 joints x (x y z) in
// metres (Kinect skeleton space, see skeleton3d.h), in Kinect SDK v1 order.
// Frame ids are video frame numbers of a 30 fps stream: not contiguous
// (skeletons come every 2 to 4 frames) and sometimes repeated. A repeated
// id keeps its first line and the repetition is counted; a decreasing id is
// a ParseError. Times: t_s = frame_id / 30, the same clock as the labels.
//
// Label file: per sequence a line `sXX_eYY`, then lines `action: start end`
// (inclusive frame ids). `NaN` for start or end (a known defect of the set)
// and an action absent from a sequence's block both mean "not labelled":
// that action has no interval and is listed in the summary; anything else
// malformed is a ParseError.
//
//   bcm::evaluation::UtkinectOptions options;
//   options.subjects = {"s01", "s02", "s03"};
//   auto data = bcm::evaluation::LoadUtkinect("/work/shared/data/skeletons/utkinect", options);
//   for (const auto& seq : data.sequences) {
//     for (const auto& interval : seq.intervals) { ... interval.start_s ... }
//   }
#ifndef BCM_EVALUATION_DATASETS_UTKINECT_READER_H_
#define BCM_EVALUATION_DATASETS_UTKINECT_READER_H_

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "bcm/evaluation/datasets/skeleton3d.h"

namespace bcm::evaluation {

// The ten actions, in the order of the label file.
enum class UtkinectAction : int {
  kWalk = 0,
  kSitDown = 1,
  kStandUp = 2,
  kPickUp = 3,
  kCarry = 4,
  kThrow = 5,
  kPush = 6,
  kPull = 7,
  kWaveHands = 8,
  kClapHands = 9,
};
inline constexpr int kNumUtkinectActions = 10;

// The label file's spelling: "walk", "sitDown", ..., "clapHands".
std::string_view ToString(UtkinectAction a);
// Throws InputError for an unknown name, listing the known ones.
UtkinectAction UtkinectActionFromString(std::string_view name);

// The body behavior evaluation protocols (docs/body-behavior.md).
enum class UtkinectProtocol : int {
  kBody3 = 0,  // "body-3": sitDown, standUp, pickUp
  kAll10 = 1,  // "all-10": the ten actions
};
std::string_view ToString(UtkinectProtocol p);
UtkinectProtocol UtkinectProtocolFromString(std::string_view name);
// The actions a protocol classifies, in enum order.
std::vector<UtkinectAction> ProtocolActions(UtkinectProtocol p);

// The UTKinect clock: frame ids count frames of a 30 fps stream.
inline constexpr double kUtkinectFrameRateHz = 30.0;

struct UtkinectInterval {
  UtkinectAction action = UtkinectAction::kWalk;
  long long start_frame = 0;  // inclusive frame ids, start <= end
  long long end_frame = 0;
  double start_s = 0.0;  // frame id / 30
  double end_s = 0.0;
  bool Contains(double t_s) const { return t_s >= start_s && t_s <= end_s; }
};

// The label file: sequence name ("s01_e01") -> intervals of its labelled
// actions (file order), and the (sequence, action) pairs not labelled.
struct UtkinectLabels {
  std::map<std::string, std::vector<UtkinectInterval>> intervals;
  std::vector<std::string> missing;  // "s01_e01 carry (NaN)", "s01_e01 push (absent)"
};

// Throws ParseError (path, line, field) for a malformed file.
UtkinectLabels ReadUtkinectLabels(const std::string& path);

struct UtkinectJointsSummary {
  int lines = 0;
  int frames = 0;
  int duplicate_frames = 0;  // lines whose frame id repeats the previous one (skipped)
  int zero_frames = 0;       // frames whose 60 coordinates are all 0 (joints invalid)
};

// Reads one joints file: joints valid with confidence 1, except in a frame
// whose 60 coordinates are all 0 (no skeleton: none in the shared files,
// but MSR Action3D has such frames), whose joints are invalid. Throws
// InputError for a missing file or a directory, ParseError for an empty
// file, a wrong column count, a number that is not finite, or a decreasing
// frame id.
Skeleton3DSequence ReadUtkinectJoints(const std::string& path,
                                      UtkinectJointsSummary* summary = nullptr);

struct UtkinectSequence {
  std::string subject;  // "s01"
  std::string episode;  // "e01"
  std::string name() const { return subject + "_" + episode; }
  Skeleton3DSequence skeletons;
  std::vector<UtkinectInterval> intervals;  // label file order
  int duplicate_frames = 0;
  int zero_frames = 0;
  // The interval of `action`, or nullptr when it is not labelled.
  const UtkinectInterval* Find(UtkinectAction action) const;
  // The labelled actions whose interval contains t_s (intervals of
  // adjacent actions may share their boundary frame).
  std::vector<UtkinectAction> ActionsAt(double t_s) const;
};

struct UtkinectOptions {
  // Subjects to load ("s01", ...); empty = every subject in the folder. A
  // subject given here without a joints file is an InputError.
  std::vector<std::string> subjects;
  bool IsValid(std::string* why) const;
};

struct UtkinectSummary {
  int sequences = 0;
  int frames = 0;
  int duplicate_frames = 0;
  int zero_frames = 0;
  int intervals = 0;
  std::vector<std::string> missing_labels;            // as UtkinectLabels::missing (selected only)
  std::vector<std::string> sequences_without_labels;  // joints file, no label block
  std::vector<std::string> empty_intervals;           // "s01_e01 walk": no skeleton frame inside
  std::string BriefReport() const;
};

struct UtkinectDataset {
  std::vector<UtkinectSequence> sequences;  // sorted by subject, episode
  UtkinectSummary summary;
};

// Loads `folder`/actionLabel.txt and the selected `joints_sXX_eYY.txt`.
// Other files are ignored. Throws InputError for a missing folder, a
// missing label file, invalid options or an unknown subject; ParseError
// from the files.
UtkinectDataset LoadUtkinect(const std::string& folder, const UtkinectOptions& options = {});

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_DATASETS_UTKINECT_READER_H_
