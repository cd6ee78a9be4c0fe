// OpenPose's per-frame JSON keypoint format, read and written, so that
// exports of OpenPose, OpenPifPaf or MMPose (in OpenPose format) feed the
// library directly and `bcm pose` writes what those tools read:
//
//   {"version":1.3,"people":[{"pose_keypoints_2d":[x0,y0,c0,x1,y1,c1,...]}]}
//
// One file per frame, named `<name>_<frame>_keypoints.json` by OpenPose.
// Each person has 18 (COCO) or 25 (BODY_25) keypoints, detected from the
// array's length (54 or 75 values); BODY_25 people are converted to the
// project's COCO-18 layout (ToCoco18: mid-hip and feet dropped). Missing
// keypoints are written, and read, as 0,0,0 (confidence 0 = missing).
// Other fields (person_id, face and hand keypoints, ...) are ignored on
// reading and written empty.
//
// Pipeline: external estimator -> *_keypoints.json -> ReadOpenPoseFolder ->
// Skeleton2D people per frame -> behavior recognition.
//
//   auto frames = bcm::perception::ReadOpenPoseFolder("out/json");
//   for (const auto& f : frames) { f.path; f.frame.people; }
//   bcm::perception::WriteOpenPoseJson("out/0001_keypoints.json", people);
#ifndef BCM_PERCEPTION_POSE_OPENPOSE_JSON_H_
#define BCM_PERCEPTION_POSE_OPENPOSE_JSON_H_

#include <string>
#include <vector>

#include "bcm/perception/pose/keypoint_layout.h"
#include "bcm/perception/skeleton.h"

namespace bcm::perception {

struct OpenPoseFrame {
  // The layout the file had (all its people share it); kCoco18 for a frame
  // without people.
  KeypointLayout layout = KeypointLayout::kCoco18;
  // Always COCO-18, in the file's order.
  std::vector<Skeleton2D> people;
};

// Parses the text of one frame; `path` is used in error messages only.
// Throws ParseError naming the path (and the line of a JSON syntax error),
// the field (e.g. "people[2].pose_keypoints_2d") and the rule for: invalid
// JSON, no "people" array, a person without "pose_keypoints_2d", a length
// other than 54 or 75 (naming the person index and the length), people of
// different layouts in one frame, a non-number, a non-finite coordinate or
// a confidence outside [0, 1].
OpenPoseFrame ParseOpenPoseJson(const std::string& text, const std::string& path);

// Reads one file. Throws InputError if it cannot be opened, ParseError as
// ParseOpenPoseJson.
OpenPoseFrame ReadOpenPoseJson(const std::string& path);

struct OpenPoseFile {
  std::string path;
  OpenPoseFrame frame;
};

// Reads every `*_keypoints.json` file of `folder` (not recursive), in the
// byte order of their names (OpenPose zero-pads the frame numbers, so this
// is frame order). Throws InputError if the folder does not exist or holds
// no such file; ParseError (for the first bad file) before returning anything.
std::vector<OpenPoseFile> ReadOpenPoseFolder(const std::string& folder);

// The JSON text of one frame, `people` written in `layout` (BODY_25 through
// ToBody25). Throws InputError (ValidateSkeleton) for a non-finite keypoint
// or a confidence outside [0, 1].
std::string ToOpenPoseJson(const std::vector<Skeleton2D>& people,
                           KeypointLayout layout = KeypointLayout::kCoco18);

// Writes ToOpenPoseJson to `path` atomically (temporary file + rename).
// Throws InputError as ToOpenPoseJson, IoError if the file cannot be written.
void WriteOpenPoseJson(const std::string& path,
                       const std::vector<Skeleton2D>& people,
                       KeypointLayout layout = KeypointLayout::kCoco18);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_POSE_OPENPOSE_JSON_H_
