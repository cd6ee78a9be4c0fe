#include "bcm/evaluation/datasets/utkinect_reader.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"

namespace bcm::evaluation {
namespace {

constexpr std::string_view kActionNames[kNumUtkinectActions] = {"walk",
                                                                "sitDown",
                                                                "standUp",
                                                                "pickUp",
                                                                "carry",
                                                                "throw",
                                                                "push",
                                                                "pull",
                                                                "waveHands",
                                                                "clapHands"};
constexpr std::string_view kProtocolNames[] = {"body-3", "all-10"};

std::string KnownList(const std::string_view* names, int n) {
  std::string known;
  for (int i = 0; i < n; ++i) known += (i ? ", " : "") + std::string(names[i]);
  return known;
}

bool IsNanToken(std::string_view t) { return t == "NaN" || t == "nan" || t == "NAN"; }

// True if `text` matches `pattern`, where '#' stands for one decimal digit
// and every other character for itself (std::regex is slow to build and
// trips GCC 12's -Wmaybe-uninitialized under the sanitizers).
bool MatchesDigitPattern(std::string_view text, std::string_view pattern) {
  if (text.size() != pattern.size()) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool digit = text[i] >= '0' && text[i] <= '9';
    if (pattern[i] == '#' ? !digit : text[i] != pattern[i]) return false;
  }
  return true;
}

}  // namespace

std::string_view ToString(UtkinectAction a) {
  const int i = static_cast<int>(a);
  BCM_CHECK(i >= 0 && i < kNumUtkinectActions, "UtkinectAction value " << i);
  return kActionNames[i];
}

UtkinectAction UtkinectActionFromString(std::string_view name) {
  for (int i = 0; i < kNumUtkinectActions; ++i) {
    if (kActionNames[i] == name) return static_cast<UtkinectAction>(i);
  }
  throw InputError("unknown UTKinect action '" + std::string(name) +
                   "' (known: " + KnownList(kActionNames, kNumUtkinectActions) + ")");
}

std::string_view ToString(UtkinectProtocol p) {
  const int i = static_cast<int>(p);
  BCM_CHECK(i >= 0 && i < 2, "UtkinectProtocol value " << i);
  return kProtocolNames[i];
}

UtkinectProtocol UtkinectProtocolFromString(std::string_view name) {
  for (int i = 0; i < 2; ++i) {
    if (kProtocolNames[i] == name) return static_cast<UtkinectProtocol>(i);
  }
  throw InputError("unknown UTKinect protocol '" + std::string(name) +
                   "' (known: " + KnownList(kProtocolNames, 2) + ")");
}

std::vector<UtkinectAction> ProtocolActions(UtkinectProtocol p) {
  if (p == UtkinectProtocol::kBody3) {
    return {UtkinectAction::kSitDown, UtkinectAction::kStandUp, UtkinectAction::kPickUp};
  }
  std::vector<UtkinectAction> all;
  for (int i = 0; i < kNumUtkinectActions; ++i) all.push_back(static_cast<UtkinectAction>(i));
  return all;
}

UtkinectLabels ReadUtkinectLabels(const std::string& path) {
  LineReader reader(path);
  UtkinectLabels labels;
  std::string current;         // sequence of the block being read
  std::set<int> seen_actions;  // actions of the current block
  auto close_block = [&]() {
    if (current.empty()) return;
    for (int a = 0; a < kNumUtkinectActions; ++a) {
      if (seen_actions.count(a) == 0) {
        labels.missing.push_back(current + " " + std::string(kActionNames[a]) + " (absent)");
      }
    }
  };
  std::string line;
  while (reader.Next(&line)) {
    const auto tokens = SplitWhitespace(line);
    if (tokens.empty()) continue;  // blank lines separate nothing in this format
    if (tokens.size() == 1 && tokens[0].find(':') == std::string_view::npos) {
      const std::string name(tokens[0]);
      if (!MatchesDigitPattern(name, "s##_e##")) {
        throw ParseError(path,
                         reader.line_number(),
                         "sequence",
                         "'" + name + "' is not a sequence name sXX_eYY");
      }
      if (labels.intervals.count(name) != 0) {
        throw ParseError(
            path, reader.line_number(), "sequence", "sequence '" + name + "' appears twice");
      }
      close_block();
      current = name;
      seen_actions.clear();
      labels.intervals[name];
      continue;
    }
    // `action: start end`; the colon may be glued to the name or not.
    std::string action_token(tokens[0]);
    std::size_t first_number = 1;
    if (!action_token.empty() && action_token.back() == ':') {
      action_token.pop_back();
    } else if (tokens.size() > 1 && tokens[1] == ":") {
      first_number = 2;
    } else {
      throw ParseError(path,
                       reader.line_number(),
                       "action",
                       "'" + line + "' is neither a sequence name nor 'action: start end'");
    }
    if (current.empty()) {
      throw ParseError(
          path, reader.line_number(), "sequence", "an action line before any sequence name line");
    }
    UtkinectAction action;
    try {
      action = UtkinectActionFromString(action_token);
    } catch (const InputError& e) {
      throw ParseError(path, reader.line_number(), "action", e.what());
    }
    if (tokens.size() != first_number + 2) {
      throw ParseError(path,
                       reader.line_number(),
                       "",
                       "expected 'action: start_frame end_frame', got " +
                           std::to_string(tokens.size() - first_number) + " numbers");
    }
    if (!seen_actions.insert(static_cast<int>(action)).second) {
      throw ParseError(path,
                       reader.line_number(),
                       "action",
                       "'" + action_token + "' appears twice in sequence " + current);
    }
    const std::string_view start_token = tokens[first_number];
    const std::string_view end_token = tokens[first_number + 1];
    if (IsNanToken(start_token) || IsNanToken(end_token)) {
      labels.missing.push_back(current + " " + action_token + " (NaN)");
      continue;
    }
    UtkinectInterval interval;
    interval.action = action;
    interval.start_frame = ParseInt(start_token, reader.Where("start_frame"));
    interval.end_frame = ParseInt(end_token, reader.Where("end_frame"));
    if (interval.start_frame < 0 || interval.end_frame < interval.start_frame) {
      throw ParseError(path,
                       reader.line_number(),
                       "end_frame",
                       "interval [" + std::to_string(interval.start_frame) + ", " +
                           std::to_string(interval.end_frame) +
                           "] must satisfy 0 <= start_frame <= end_frame");
    }
    interval.start_s = static_cast<double>(interval.start_frame) / kUtkinectFrameRateHz;
    interval.end_s = static_cast<double>(interval.end_frame) / kUtkinectFrameRateHz;
    labels.intervals[current].push_back(interval);
  }
  close_block();
  if (labels.intervals.empty()) {
    throw ParseError(path, 0, "", "no sequence in the label file (empty file?)");
  }
  return labels;
}

Skeleton3DSequence ReadUtkinectJoints(const std::string& path, UtkinectJointsSummary* summary) {
  LineReader reader(path);
  Skeleton3DSequence sequence;
  sequence.source = path;
  sequence.rate_hz = kUtkinectFrameRateHz;
  UtkinectJointsSummary local;
  constexpr std::size_t kColumns = 1 + 3 * kNumKinectJoints;
  static const char* kAxes[3] = {"x", "y", "z"};
  std::string line;
  while (reader.Next(&line)) {
    const auto tokens = SplitWhitespace(line);
    if (tokens.empty()) {
      throw ParseError(path, reader.line_number(), "", "empty line in a joints file");
    }
    ++local.lines;
    if (tokens.size() != kColumns) {
      throw ParseError(path,
                       reader.line_number(),
                       "",
                       "expected " + std::to_string(kColumns) +
                           " columns (frame_id and 20 joints x y z), got " +
                           std::to_string(tokens.size()) + " (truncated line?)");
    }
    const long long frame_id = ParseInt(tokens[0], reader.Where("frame_id"));
    if (frame_id < 0) {
      throw ParseError(
          path, reader.line_number(), "frame_id", "value " + std::to_string(frame_id) + " is < 0");
    }
    Skeleton3D frame;
    frame.frame = frame_id;
    frame.t_s = static_cast<double>(frame_id) / kUtkinectFrameRateHz;
    for (int j = 0; j < kNumKinectJoints; ++j) {
      Joint3D& joint = frame.joints[j];
      for (int a = 0; a < 3; ++a) {
        const std::string field =
            std::string(ToString(static_cast<KinectJoint>(j))) + "." + kAxes[a];
        joint.p_kinect[a] = ParseDouble(tokens[1 + 3 * j + a], reader.Where(field));
      }
      joint.valid = true;
      joint.confidence = 1.0;
    }
    const bool all_zero = std::all_of(frame.joints.begin(),
                                      frame.joints.end(),
                                      [](const Joint3D& j) { return j.p_kinect.isZero(0.0); });
    if (!sequence.frames.empty()) {
      const long long previous = sequence.frames.back().frame;
      if (frame_id == previous) {
        ++local.duplicate_frames;  // the set's known repetition: keep the first line
        continue;
      }
      if (frame_id < previous) {
        throw ParseError(path,
                         reader.line_number(),
                         "frame_id",
                         "value " + std::to_string(frame_id) + " is before the previous frame id " +
                             std::to_string(previous) + " (frame ids must not decrease)");
      }
    }
    if (all_zero) {
      for (Joint3D& j : frame.joints) j = Joint3D{};
      ++local.zero_frames;
    }
    sequence.frames.push_back(frame);
  }
  if (sequence.frames.empty())
    throw ParseError(path, 0, "", "no frame in the joints file (empty file)");
  local.frames = static_cast<int>(sequence.frames.size());
  if (summary != nullptr) *summary = local;
  return sequence;
}

const UtkinectInterval* UtkinectSequence::Find(UtkinectAction action) const {
  for (const UtkinectInterval& i : intervals) {
    if (i.action == action) return &i;
  }
  return nullptr;
}

std::vector<UtkinectAction> UtkinectSequence::ActionsAt(double t_s) const {
  std::vector<UtkinectAction> actions;
  for (const UtkinectInterval& i : intervals) {
    if (i.Contains(t_s)) actions.push_back(i.action);
  }
  return actions;
}

bool UtkinectOptions::IsValid(std::string* why) const {
  OptionCheck check(why);
  std::set<std::string> seen;
  for (const std::string& s : subjects) {
    const std::string quoted = "'" + s + "'";
    check.Rule(
        MatchesDigitPattern(s, "s##"), "subjects:", quoted, "is not a subject name sXX (e.g. s01)");
    if (check.ok()) check.Rule(seen.insert(s).second, "subjects:", quoted, "is given twice");
  }
  return check.ok();
}

std::string UtkinectSummary::BriefReport() const {
  std::ostringstream out;
  out << sequences << " sequences, " << frames << " frames (" << duplicate_frames
      << " duplicate lines skipped, " << zero_frames << " all-zero), " << intervals
      << " labelled intervals, " << missing_labels.size() << " labels missing, "
      << sequences_without_labels.size() << " sequences without labels, " << empty_intervals.size()
      << " intervals without frames";
  return out.str();
}

UtkinectDataset LoadUtkinect(const std::string& folder, const UtkinectOptions& options) {
  ThrowIfInvalid(options, "LoadUtkinect: invalid options: ");
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(folder, error)) {
    throw InputError("UTKinect folder '" + folder + "' is not a directory");
  }
  const UtkinectLabels labels = ReadUtkinectLabels(folder + "/actionLabel.txt");

  std::vector<std::pair<std::string, std::string>> found;  // subject, episode
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    // joints_sXX_eYY.txt
    const std::string name = entry.path().filename().string();
    if (MatchesDigitPattern(name, "joints_s##_e##.txt")) {
      found.emplace_back(name.substr(7, 3), name.substr(11, 3));
    }
  }
  std::sort(found.begin(), found.end());
  const std::set<std::string> wanted(options.subjects.begin(), options.subjects.end());
  for (const std::string& s : wanted) {
    const bool present =
        std::any_of(found.begin(), found.end(), [&](const auto& f) { return f.first == s; });
    if (!present) {
      std::string available;
      for (const auto& f : found) {
        if (available.find(f.first) == std::string::npos) {
          available += (available.empty() ? "" : ", ") + f.first;
        }
      }
      throw InputError("LoadUtkinect: subject '" + s + "' has no joints file in '" + folder +
                       "' (subjects there: " + (available.empty() ? "none" : available) + ")");
    }
  }

  UtkinectDataset data;
  for (const auto& [subject, episode] : found) {
    if (!wanted.empty() && wanted.count(subject) == 0) continue;
    UtkinectSequence seq;
    seq.subject = subject;
    seq.episode = episode;
    UtkinectJointsSummary joints;
    seq.skeletons =
        ReadUtkinectJoints(folder + "/joints_" + subject + "_" + episode + ".txt", &joints);
    seq.duplicate_frames = joints.duplicate_frames;
    seq.zero_frames = joints.zero_frames;
    const auto it = labels.intervals.find(seq.name());
    if (it == labels.intervals.end()) {
      data.summary.sequences_without_labels.push_back(seq.name());
    } else {
      seq.intervals = it->second;
    }
    for (const std::string& m : labels.missing) {
      if (m.compare(0, seq.name().size() + 1, seq.name() + " ") == 0) {
        data.summary.missing_labels.push_back(m);
      }
    }
    for (const UtkinectInterval& interval : seq.intervals) {
      const bool any = std::any_of(
          seq.skeletons.frames.begin(), seq.skeletons.frames.end(), [&](const Skeleton3D& f) {
            return f.frame >= interval.start_frame && f.frame <= interval.end_frame;
          });
      if (!any) {
        data.summary.empty_intervals.push_back(seq.name() + " " +
                                               std::string(ToString(interval.action)));
      }
    }
    ++data.summary.sequences;
    data.summary.frames += joints.frames;
    data.summary.duplicate_frames += joints.duplicate_frames;
    data.summary.zero_frames += joints.zero_frames;
    data.summary.intervals += static_cast<int>(seq.intervals.size());
    data.sequences.push_back(std::move(seq));
  }
  return data;
}

}  // namespace bcm::evaluation
