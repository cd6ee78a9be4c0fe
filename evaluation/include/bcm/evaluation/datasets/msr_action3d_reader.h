// Reader of the MSR Action3D skeletons (Li, Zhang, Liu, CVPRW 2010): files
// `aAA_sSS_eEE_skeleton3D.txt` of 20 lines `x y z c` per frame at 15 fps,
// reordered into the canonical Kinect SDK v1 joint order of skeleton3d.h.
// Hand behavior evaluates on it: hand-5 = a01, a03, a05, a06,
// a10; all-20 = every action; subjects split for train and test.
//
// Pipeline: files -> MsrAction3dDataset (here) -> ResampleSkeleton3D and
// KinectProjector (kinect_projection.h) -> 2D intervals -> hand behavior.
//
// The file's joint order (MsrJoint): 1 R_shoulder 2 L_shoulder 3 neck
// 4 spine 5 R_hip 6 L_hip 7 hip_center 8 R_elbow 9 L_elbow 10 R_wrist
// 11 L_wrist 12 R_hand 13 L_hand 14 R_knee 15 L_knee 16 R_ankle 17 L_ankle
// 18 R_foot 19 L_foot 20 head; neck maps to shoulder_center.
// Coordinates are metres in the same frame as UTKinect (y up, z depth):
// the head is above the hips in every frame.
//
// Left and right. The file's "R_" joints sit where UTKinect's left joints
// sit (smaller x), and in the shared data the limb that performs the
// one-limb actions is the file's "L_" one: the wrist that rises highest in
// a01 (high arm wave) and the wrist that comes closest to the camera in
// a03 (hammer), a05 (forward punch) and a06 (high throw), in 60 of 60
// files; the ankle that comes closest in a14 (forward kick) in 13 of 15
// (s03 e01 and e02 kick with the other leg). Taking the subjects to act
// with their right limb (the data set's protocol; an assumption, not in
// the files), the file's "R_"/"L_" name the image sides, not the person's: by
// default (`swap_sides`) file R_x becomes KinectJoint x_L and vice versa,
// which makes the projection a true camera view of a facing person (left
// shoulder on the image's right) whose acting hand is the right one.
//
// Column c is the tracker's score, kept as Joint3D::confidence (0 for the
// joints it inferred: neck, spine, hip centre, feet). A frame whose 20
// joints are all (0, 0, 0) is a known defect of the set: its joints are
// marked invalid and counted; a file of only such frames is skipped by
// LoadMsrAction3d and listed in its summary.
//
//   bcm::evaluation::MsrAction3dOptions options;
//   options.actions = bcm::evaluation::MsrActionSetActions(bcm::evaluation::MsrActionSet::kHand5);
//   options.subjects = {1, 3, 5};
//   auto data = bcm::evaluation::LoadMsrAction3d("/work/shared/data/skeletons/msr_action3d",
//                                                options);
#ifndef BCM_EVALUATION_DATASETS_MSR_ACTION3D_READER_H_
#define BCM_EVALUATION_DATASETS_MSR_ACTION3D_READER_H_

#include <string>
#include <string_view>
#include <vector>

#include "bcm/evaluation/datasets/skeleton3d.h"

namespace bcm::evaluation {

// The joints in the file's order, with the file's names (0-based here:
// kRShoulder = 0 is the README's joint 1).
enum class MsrJoint : int {
  kRShoulder = 0,
  kLShoulder = 1,
  kNeck = 2,
  kSpine = 3,
  kRHip = 4,
  kLHip = 5,
  kHipCenter = 6,
  kRElbow = 7,
  kLElbow = 8,
  kRWrist = 9,
  kLWrist = 10,
  kRHand = 11,
  kLHand = 12,
  kRKnee = 13,
  kLKnee = 14,
  kRAnkle = 15,
  kLAnkle = 16,
  kRFoot = 17,
  kLFoot = 18,
  kHead = 19,
};
inline constexpr int kNumMsrJoints = 20;

// "R_shoulder", "L_shoulder", "neck", ..., "head" (the README's spelling).
std::string_view ToString(MsrJoint j);
MsrJoint MsrJointFromString(std::string_view name);
// The canonical joint a file joint goes to (see "Left and right" above).
KinectJoint ToKinectJoint(MsrJoint j, bool swap_sides);

inline constexpr double kMsrAction3dFrameRateHz = 15.0;
inline constexpr int kNumMsrActions = 20;
// The action sets of the hand behavior evaluation (docs/hand-behavior.md).
enum class MsrActionSet : int {
  kHand5 = 0,  // "hand-5": a01 high arm wave, a03 hammer, a05 forward punch,
               // a06 high throw, a10 hand clap
  kAll20 = 1,  // "all-20": a01..a20
};
std::string_view ToString(MsrActionSet set);
// Throws InputError for an unknown name, listing the known ones.
MsrActionSet MsrActionSetFromString(std::string_view name);
// The action numbers of a set, ascending ({1, 3, 5, 6, 10} for hand-5).
std::vector<int> MsrActionSetActions(MsrActionSet set);
// "high arm wave", ..., "pick up & throw" for 1..20; InputError otherwise.
std::string_view MsrActionName(int action);

// Parsed from "a01_s03_e02_skeleton3D.txt".
struct MsrAction3dFileName {
  int action = 0;   // 1..20
  int subject = 0;  // 1..10
  int episode = 0;  // 1..3
};
// Throws InputError naming the file unless its base name matches
// aAA_sSS_eEE_skeleton3D.txt with numbers in range.
MsrAction3dFileName ParseMsrAction3dFileName(const std::string& path);

struct MsrAction3dOptions {
  std::vector<int> actions;   // 1..20; empty = all
  std::vector<int> subjects;  // 1..10; empty = all
  bool swap_sides = true;     // see "Left and right" above
  bool IsValid(std::string* why) const;
};

struct MsrAction3dSequence {
  int action = 0;
  int subject = 0;
  int episode = 0;
  Skeleton3DSequence skeletons;  // t_s = frame index / 15
  int zero_frames = 0;           // all-zero frames (joints invalid)
  bool AllZero() const { return zero_frames == static_cast<int>(skeletons.frames.size()); }
  std::string name() const;  // "a01_s03_e02"
};

// Reads one file. Throws InputError for a bad name, a missing file or a
// directory; ParseError for an empty file, a line without exactly 4
// numbers, a non-finite number, a confidence outside [0, 1] or a line
// count not a multiple of 20.
MsrAction3dSequence ReadMsrAction3dFile(const std::string& path, bool swap_sides = true);

struct MsrAction3dSummary {
  int files = 0;                              // matching files selected
  int sequences = 0;                          // returned
  int frames = 0;                             // in returned sequences
  int zero_frames = 0;                        // all-zero frames inside returned sequences
  std::vector<std::string> skipped_all_zero;  // "a13_s09_e02"
  int other_files = 0;                        // files in the folder not named like a skeleton file
  std::string BriefReport() const;
};

struct MsrAction3dDataset {
  std::vector<MsrAction3dSequence> sequences;  // sorted by action, subject, episode
  MsrAction3dSummary summary;
};

// Loads the selected files of `folder`. Throws InputError for a missing
// folder, invalid options, or a selection with no file; ParseError from
// the files.
MsrAction3dDataset LoadMsrAction3d(const std::string& folder,
                                   const MsrAction3dOptions& options = {});

}  // namespace bcm::evaluation

#endif  // BCM_EVALUATION_DATASETS_MSR_ACTION3D_READER_H_
