#include "bcm/perception/pose/openpose_json.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bcm/core/error.h"

namespace bcm::perception {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// 1-based line of byte offset `byte` of `text`.
std::size_t LineOf(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + byte, '\n'));
}

std::string JsonType(const json& v) { return v.type_name(); }

}  // namespace

OpenPoseFrame ParseOpenPoseJson(const std::string& text, const std::string& path) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is 1-based and points at (or just past) the offending character.
    throw ParseError(path,
                     LineOf(text, e.byte > 0 ? e.byte - 1 : 0),
                     "",
                     std::string("invalid JSON: ") + e.what());
  }
  if (!doc.is_object()) {
    throw ParseError(
        path,
        0,
        "",
        "the top level is a JSON " + JsonType(doc) + "; an OpenPose frame is an object");
  }
  const auto people_it = doc.find("people");
  if (people_it == doc.end()) {
    throw ParseError(path, 0, "people", "missing: an OpenPose frame has a \"people\" array");
  }
  if (!people_it->is_array()) {
    throw ParseError(path, 0, "people", "is a " + JsonType(*people_it) + ", not an array");
  }
  OpenPoseFrame frame;
  int first_count = 0;
  for (std::size_t i = 0; i < people_it->size(); ++i) {
    const json& person = (*people_it)[i];
    const std::string where = "people[" + std::to_string(i) + "]";
    if (!person.is_object()) {
      throw ParseError(path, 0, where, "is a " + JsonType(person) + ", not an object");
    }
    const auto kp_it = person.find("pose_keypoints_2d");
    const std::string field = where + ".pose_keypoints_2d";
    if (kp_it == person.end()) throw ParseError(path, 0, field, "missing");
    if (!kp_it->is_array()) {
      throw ParseError(path, 0, field, "is a " + JsonType(*kp_it) + ", not an array");
    }
    const std::size_t n = kp_it->size();
    if (n != 3 * kNumCoco18 && n != 3 * kNumBody25) {
      std::ostringstream out;
      out << "person " << i << " has " << n << " values; expected " << 3 * kNumCoco18
          << " (18 COCO keypoints x 3) or " << 3 * kNumBody25 << " (25 BODY_25 keypoints x 3)";
      throw ParseError(path, 0, field, out.str());
    }
    const int count = static_cast<int>(n / 3);
    if (i == 0) {
      first_count = count;
    } else if (count != first_count) {
      std::ostringstream out;
      out << "person " << i << " has " << count << " keypoints but person 0 has " << first_count
          << "; one frame has one layout";
      throw ParseError(path, 0, field, out.str());
    }
    std::vector<Keypoint2D> keypoints(count);
    for (int k = 0; k < count; ++k) {
      double v[3];
      for (int c = 0; c < 3; ++c) {
        const json& value = (*kp_it)[3 * k + c];
        const std::string value_field = field + "[" + std::to_string(3 * k + c) + "]";
        if (!value.is_number()) {
          throw ParseError(path, 0, value_field, "is a " + JsonType(value) + ", not a number");
        }
        v[c] = value.get<double>();
        if (!std::isfinite(v[c])) throw ParseError(path, 0, value_field, "is not finite");
      }
      if (!(v[2] >= 0.0 && v[2] <= 1.0)) {
        std::ostringstream out;
        out << "person " << i << " keypoint " << k << " confidence " << v[2]
            << " is outside [0, 1]";
        throw ParseError(path, 0, field + "[" + std::to_string(3 * k + 2) + "]", out.str());
      }
      keypoints[k] = Keypoint2D{Eigen::Vector2d(v[0], v[1]), v[2]};
    }
    if (count == kNumCoco18) {
      Skeleton2D s;
      std::copy(keypoints.begin(), keypoints.end(), s.keypoints.begin());
      frame.people.push_back(s);
    } else {
      Body25Skeleton b;
      std::copy(keypoints.begin(), keypoints.end(), b.keypoints.begin());
      frame.people.push_back(ToCoco18(b));
    }
  }
  frame.layout = first_count == kNumBody25 ? KeypointLayout::kBody25 : KeypointLayout::kCoco18;
  return frame;
}

OpenPoseFrame ReadOpenPoseJson(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, not a JSON file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be opened for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError(path + ": read failed");
  return ParseOpenPoseJson(text.str(), path);
}

std::vector<OpenPoseFile> ReadOpenPoseFolder(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder + ": no such folder");
  static const std::string kSuffix = "_keypoints.json";
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() >= kSuffix.size() &&
        name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) == 0 &&
        !entry.is_directory()) {
      names.push_back(name);
    }
  }
  if (ec) throw IoError(folder + ": cannot list the folder: " + ec.message());
  if (names.empty()) throw InputError(folder + ": holds no *_keypoints.json file");
  std::sort(names.begin(), names.end());
  std::vector<OpenPoseFile> files;
  files.reserve(names.size());
  for (const std::string& name : names) {
    const std::string path = (fs::path(folder) / name).string();
    files.push_back(OpenPoseFile{path, ReadOpenPoseJson(path)});
  }
  return files;
}

std::string ToOpenPoseJson(const std::vector<Skeleton2D>& people, KeypointLayout layout) {
  for (std::size_t i = 0; i < people.size(); ++i) {
    ValidateSkeleton(people[i], "ToOpenPoseJson: person " + std::to_string(i));
  }
  json doc;
  doc["version"] = 1.3;
  doc["people"] = json::array();
  for (const Skeleton2D& s : people) {
    json values = json::array();
    auto add = [&values](const Keypoint2D& k) {
      if (k.IsPresent()) {
        values.push_back(k.p.x());
        values.push_back(k.p.y());
        values.push_back(k.confidence);
      } else {
        values.push_back(0.0);
        values.push_back(0.0);
        values.push_back(0.0);
      }
    };
    if (layout == KeypointLayout::kCoco18) {
      for (const Keypoint2D& k : s.keypoints) add(k);
    } else {
      for (const Keypoint2D& k : ToBody25(s).keypoints) add(k);
    }
    json person;
    person["person_id"] = json::array({-1});
    person["pose_keypoints_2d"] = values;
    person["face_keypoints_2d"] = json::array();
    person["hand_left_keypoints_2d"] = json::array();
    person["hand_right_keypoints_2d"] = json::array();
    person["pose_keypoints_3d"] = json::array();
    person["face_keypoints_3d"] = json::array();
    person["hand_left_keypoints_3d"] = json::array();
    person["hand_right_keypoints_3d"] = json::array();
    doc["people"].push_back(person);
  }
  return doc.dump();
}

void WriteOpenPoseJson(const std::string& path,
                       const std::vector<Skeleton2D>& people,
                       KeypointLayout layout) {
  const std::string text = ToOpenPoseJson(people, layout);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path + ": cannot be opened for writing");
    out << text << "\n";
    out.flush();
    if (!out) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw IoError(path + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw IoError(path + ": cannot be written: " + ec.message());
  }
}

}  // namespace bcm::perception
