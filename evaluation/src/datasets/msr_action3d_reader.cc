#include "bcm/evaluation/datasets/msr_action3d_reader.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"

namespace bcm::evaluation {
namespace {

constexpr std::string_view kMsrJointNames[kNumMsrJoints] = {
    "R_shoulder", "L_shoulder", "neck",    "spine",   "R_hip",  "L_hip",  "hip_center",
    "R_elbow",    "L_elbow",    "R_wrist", "L_wrist", "R_hand", "L_hand", "R_knee",
    "L_knee",     "R_ankle",    "L_ankle", "R_foot",  "L_foot", "head"};

constexpr std::string_view kActionNames[kNumMsrActions] = {
    "high arm wave", "horizontal arm wave", "hammer",        "hand catch",
    "forward punch", "high throw",          "draw x",        "draw tick",
    "draw circle",   "hand clap",           "two hand wave", "side boxing",
    "bend",          "forward kick",        "side kick",     "jogging",
    "tennis swing",  "tennis serve",        "golf swing",    "pick up & throw"};

using K = KinectJoint;
// File joint -> canonical joint, taking the file's sides literally.
constexpr std::array<KinectJoint, kNumMsrJoints> kLiteral = {
    K::kShoulderR, K::kShoulderL, K::kShoulderCenter, K::kSpine,  K::kHipR,
    K::kHipL,      K::kHipCenter, K::kElbowR,         K::kElbowL, K::kWristR,
    K::kWristL,    K::kHandR,     K::kHandL,          K::kKneeR,  K::kKneeL,
    K::kAnkleR,    K::kAnkleL,    K::kFootR,          K::kFootL,  K::kHead};

KinectJoint SwapSide(KinectJoint j) {
  switch (j) {
    case K::kShoulderL:
      return K::kShoulderR;
    case K::kElbowL:
      return K::kElbowR;
    case K::kWristL:
      return K::kWristR;
    case K::kHandL:
      return K::kHandR;
    case K::kHipL:
      return K::kHipR;
    case K::kKneeL:
      return K::kKneeR;
    case K::kAnkleL:
      return K::kAnkleR;
    case K::kFootL:
      return K::kFootR;
    case K::kShoulderR:
      return K::kShoulderL;
    case K::kElbowR:
      return K::kElbowL;
    case K::kWristR:
      return K::kWristL;
    case K::kHandR:
      return K::kHandL;
    case K::kHipR:
      return K::kHipL;
    case K::kKneeR:
      return K::kKneeL;
    case K::kAnkleR:
      return K::kAnkleL;
    case K::kFootR:
      return K::kFootL;
    default:
      return j;
  }
}

std::string TwoDigits(int n) {
  char buffer[8];
  std::snprintf(buffer, sizeof(buffer), "%02d", n);
  return buffer;
}

// Splits "a<A>_s<S>_e<E>_skeleton3D.txt" into its three numbers, each one or
// more decimal digits (`digits` = the exact count required, 0 = any).
// Hand-written: std::regex is slow to build and trips GCC 12's
// -Wmaybe-uninitialized under the sanitizers.
bool SplitSkeletonFileName(std::string_view name, std::size_t digits, int numbers[3]) {
  constexpr std::string_view kPrefixes[3] = {"a", "_s", "_e"};
  constexpr std::string_view kSuffix = "_skeleton3D.txt";
  std::size_t i = 0;
  for (int k = 0; k < 3; ++k) {
    if (name.substr(i, kPrefixes[k].size()) != kPrefixes[k]) return false;
    i += kPrefixes[k].size();
    const std::size_t start = i;
    int value = 0;
    while (i < name.size() && name[i] >= '0' && name[i] <= '9' && i - start < 9) {
      value = value * 10 + (name[i] - '0');
      ++i;
    }
    if (i == start || (digits != 0 && i - start != digits)) return false;
    numbers[k] = value;
  }
  return name.substr(i) == kSuffix;
}

}  // namespace

std::string_view ToString(MsrJoint j) {
  const int i = static_cast<int>(j);
  BCM_CHECK(i >= 0 && i < kNumMsrJoints, "MsrJoint value " << i);
  return kMsrJointNames[i];
}

MsrJoint MsrJointFromString(std::string_view name) {
  for (int i = 0; i < kNumMsrJoints; ++i) {
    if (kMsrJointNames[i] == name) return static_cast<MsrJoint>(i);
  }
  std::string known;
  for (int i = 0; i < kNumMsrJoints; ++i) known += (i ? ", " : "") + std::string(kMsrJointNames[i]);
  throw InputError("unknown MSR Action3D joint '" + std::string(name) + "' (known: " + known + ")");
}

KinectJoint ToKinectJoint(MsrJoint j, bool swap_sides) {
  const int i = static_cast<int>(j);
  BCM_CHECK(i >= 0 && i < kNumMsrJoints, "MsrJoint value " << i);
  return swap_sides ? SwapSide(kLiteral[i]) : kLiteral[i];
}

std::string_view ToString(MsrActionSet set) {
  switch (set) {
    case MsrActionSet::kHand5:
      return "hand-5";
    case MsrActionSet::kAll20:
      return "all-20";
  }
  BCM_CHECK(false, "MsrActionSet value " << static_cast<int>(set));
  return {};
}

MsrActionSet MsrActionSetFromString(std::string_view name) {
  if (name == "hand-5") return MsrActionSet::kHand5;
  if (name == "all-20") return MsrActionSet::kAll20;
  throw InputError("unknown MSR Action3D action set '" + std::string(name) +
                   "' (known: hand-5, all-20)");
}

std::vector<int> MsrActionSetActions(MsrActionSet set) {
  if (set == MsrActionSet::kHand5) return {1, 3, 5, 6, 10};
  std::vector<int> all;
  for (int a = 1; a <= kNumMsrActions; ++a) all.push_back(a);
  return all;
}

std::string_view MsrActionName(int action) {
  if (action < 1 || action > kNumMsrActions) {
    throw InputError("MSR Action3D action " + std::to_string(action) + " is outside 1..20");
  }
  return kActionNames[action - 1];
}

MsrAction3dFileName ParseMsrAction3dFileName(const std::string& path) {
  const std::string base = std::filesystem::path(path).filename().string();
  int numbers[3] = {0, 0, 0};
  if (!SplitSkeletonFileName(base, 2, numbers)) {
    throw InputError("MSR Action3D file '" + path +
                     "': name is not aAA_sSS_eEE_skeleton3D.txt (e.g. a01_s01_e01_skeleton3D.txt)");
  }
  MsrAction3dFileName name{numbers[0], numbers[1], numbers[2]};
  std::string problem;
  if (name.action < 1 || name.action > kNumMsrActions) {
    problem = "action " + std::to_string(name.action) + " is outside 1..20";
  } else if (name.subject < 1 || name.subject > 10) {
    problem = "subject " + std::to_string(name.subject) + " is outside 1..10";
  } else if (name.episode < 1 || name.episode > 3) {
    problem = "episode " + std::to_string(name.episode) + " is outside 1..3";
  }
  if (!problem.empty()) throw InputError("MSR Action3D file '" + path + "': " + problem);
  return name;
}

bool MsrAction3dOptions::IsValid(std::string* why) const {
  OptionCheck check(why);
  std::set<int> seen_a, seen_s;
  for (int a : actions) {
    check.Rule(a >= 1 && a <= kNumMsrActions, "actions:", a, "is outside 1..20");
    if (check.ok()) check.Rule(seen_a.insert(a).second, "actions:", a, "is given twice");
  }
  for (int s : subjects) {
    check.Rule(s >= 1 && s <= 10, "subjects:", s, "is outside 1..10");
    if (check.ok()) check.Rule(seen_s.insert(s).second, "subjects:", s, "is given twice");
  }
  return check.ok();
}

std::string MsrAction3dSequence::name() const {
  return "a" + TwoDigits(action) + "_s" + TwoDigits(subject) + "_e" + TwoDigits(episode);
}

MsrAction3dSequence ReadMsrAction3dFile(const std::string& path, bool swap_sides) {
  const MsrAction3dFileName parsed = ParseMsrAction3dFileName(path);
  LineReader reader(path);
  MsrAction3dSequence seq;
  seq.action = parsed.action;
  seq.subject = parsed.subject;
  seq.episode = parsed.episode;
  seq.skeletons.source = path;
  seq.skeletons.rate_hz = kMsrAction3dFrameRateHz;
  static const char* kFields[4] = {"x", "y", "z", "c"};
  std::string line;
  Skeleton3D frame;
  int joint = 0;
  bool all_zero = true;
  while (reader.Next(&line)) {
    const auto tokens = SplitWhitespace(line);
    const std::string joint_name(kMsrJointNames[joint]);
    if (tokens.size() != 4) {
      throw ParseError(path,
                       reader.line_number(),
                       "",
                       "expected 4 numbers 'x y z c' (joint " + joint_name + "), got " +
                           std::to_string(tokens.size()) + " (truncated or empty line?)");
    }
    double v[4];
    for (int a = 0; a < 4; ++a)
      v[a] = ParseDouble(tokens[a], reader.Where(joint_name + "." + kFields[a]));
    if (v[3] < 0.0 || v[3] > 1.0) {
      throw ParseError(path,
                       reader.line_number(),
                       joint_name + ".c",
                       "value " + std::string(tokens[3]) + " is outside [0, 1]");
    }
    Joint3D& j = frame[ToKinectJoint(static_cast<MsrJoint>(joint), swap_sides)];
    j.p_kinect = Eigen::Vector3d(v[0], v[1], v[2]);
    j.confidence = v[3];
    j.valid = true;
    all_zero = all_zero && v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0;
    if (++joint == kNumMsrJoints) {
      const long long index = static_cast<long long>(seq.skeletons.frames.size());
      frame.frame = index;
      frame.t_s = static_cast<double>(index) / kMsrAction3dFrameRateHz;
      if (all_zero) {
        // The set's known defect: no skeleton in this frame. Keep the frame
        // (time stays regular) but with no valid joint.
        for (Joint3D& z : frame.joints) z = Joint3D{};
        ++seq.zero_frames;
      }
      seq.skeletons.frames.push_back(frame);
      frame = Skeleton3D{};
      joint = 0;
      all_zero = true;
    }
  }
  if (joint != 0) {
    throw ParseError(path,
                     reader.line_number(),
                     "",
                     std::to_string(reader.line_number()) +
                         " lines is not a multiple of 20 joints per frame (truncated file?)");
  }
  if (seq.skeletons.frames.empty())
    throw ParseError(path, 0, "", "no frame in the file (empty file)");
  return seq;
}

std::string MsrAction3dSummary::BriefReport() const {
  std::ostringstream out;
  out << files << " files, " << sequences << " sequences, " << frames << " frames (" << zero_frames
      << " all-zero), " << skipped_all_zero.size() << " all-zero sequences skipped, " << other_files
      << " other files ignored";
  return out.str();
}

MsrAction3dDataset LoadMsrAction3d(const std::string& folder, const MsrAction3dOptions& options) {
  ThrowIfInvalid(options, "LoadMsrAction3d: invalid options: ");
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(folder, error)) {
    throw InputError("MSR Action3D folder '" + folder + "' is not a directory");
  }
  const std::set<int> actions(options.actions.begin(), options.actions.end());
  const std::set<int> subjects(options.subjects.begin(), options.subjects.end());
  std::vector<std::pair<std::array<int, 3>, std::string>> selected;
  MsrAction3dDataset data;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    const std::string base = entry.path().filename().string();
    int numbers[3] = {0, 0, 0};
    if (!SplitSkeletonFileName(base, 0, numbers)) {
      ++data.summary.other_files;
      continue;
    }
    // Named like a skeleton file: a bad number in it is an error, not a skip.
    const MsrAction3dFileName name = ParseMsrAction3dFileName(entry.path().string());
    if (!actions.empty() && actions.count(name.action) == 0) continue;
    if (!subjects.empty() && subjects.count(name.subject) == 0) continue;
    selected.push_back({{name.action, name.subject, name.episode}, entry.path().string()});
  }
  if (selected.empty()) {
    throw InputError("LoadMsrAction3d: no skeleton file in '" + folder +
                     "' matches the selected actions and subjects");
  }
  std::sort(selected.begin(), selected.end());
  data.summary.files = static_cast<int>(selected.size());
  for (const auto& [key, path] : selected) {
    MsrAction3dSequence seq = ReadMsrAction3dFile(path, options.swap_sides);
    if (seq.AllZero()) {
      data.summary.skipped_all_zero.push_back(seq.name());
      continue;
    }
    ++data.summary.sequences;
    data.summary.frames += static_cast<int>(seq.skeletons.frames.size());
    data.summary.zero_frames += seq.zero_frames;
    data.sequences.push_back(std::move(seq));
  }
  return data;
}

}  // namespace bcm::evaluation
