#include "bcm/estimation/slam/ros_map.h"

#include <cctype>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"

namespace bcm::estimation {
namespace {

std::string BaseName(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The YAML keys ReadRosMap uses.
struct RosMapYaml {
  std::string image;
  double resolution = -1.0, origin_x = 0.0, origin_y = 0.0, occupied_thresh = 0.65;
  int negate = 0;
};

RosMapYaml ReadYaml(const std::string& yaml_path) {
  RequireRegularFile(yaml_path, "occupancy map YAML");
  std::ifstream in(yaml_path);
  std::string line;
  RosMapYaml y;
  bool have_origin = false;
  std::size_t number = 0;
  auto fail = [&](const std::string& field, const std::string& message) {
    throw ParseError(yaml_path, number, field, message);
  };
  auto number_of = [&](const std::string& field, std::string text) {
    text.erase(0, text.find_first_not_of(" \t"));
    text.erase(text.find_last_not_of(" \t\r") + 1);
    return ParseDouble(text, SourceLocation{yaml_path, number, field});
  };
  while (std::getline(in, line)) {
    ++number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon), value = line.substr(colon + 1);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key == "image") {
      value.erase(0, value.find_first_not_of(" \t\"'"));
      value.erase(value.find_last_not_of(" \t\r\"'") + 1);
      y.image = value;
    } else if (key == "resolution") {
      y.resolution = number_of(key, value);
      if (!(y.resolution > 0)) fail(key, "must be > 0");
    } else if (key == "origin") {
      const std::size_t a = value.find('['), b = value.find(']');
      if (a == std::string::npos || b == std::string::npos || b < a) {
        fail(key, "must be a list [x, y, yaw]");
      }
      std::vector<std::string> parts;
      std::stringstream ss(value.substr(a + 1, b - a - 1));
      std::string part;
      while (std::getline(ss, part, ',')) parts.push_back(part);
      if (parts.size() != 3) fail(key, "must have 3 entries [x, y, yaw]");
      y.origin_x = number_of(key, parts[0]);
      y.origin_y = number_of(key, parts[1]);
      if (number_of(key, parts[2]) != 0.0) fail(key, "a rotated map (yaw != 0) is not supported");
      have_origin = true;
    } else if (key == "negate") {
      y.negate = static_cast<int>(number_of(key, value));
      if (y.negate != 0 && y.negate != 1) fail(key, "must be 0 or 1");
    } else if (key == "occupied_thresh") {
      y.occupied_thresh = number_of(key, value);
      if (!(y.occupied_thresh > 0 && y.occupied_thresh < 1)) fail(key, "must be in (0, 1)");
    }
  }
  number = 0;
  if (y.image.empty()) fail("image", "missing");
  if (y.resolution <= 0) fail("resolution", "missing");
  if (!have_origin) fail("origin", "missing");
  return y;
}

// The next whitespace-separated token of a PGM, '#' comments skipped.
std::string PgmToken(std::istream& pgm) {
  std::string t;
  while (pgm) {
    const int c = pgm.get();
    if (c == '#') {
      while (pgm && pgm.get() != '\n') {
      }
      continue;
    }
    if (c == EOF) break;
    if (std::isspace(c)) {
      if (!t.empty()) break;
      continue;
    }
    t.push_back(static_cast<char>(c));
  }
  return t;
}

// The image of `y` (found from the YAML's folder), thresholded as map_server does.
RosMap ReadPgm(const std::string& yaml_path, const RosMapYaml& y) {
  const std::filesystem::path pgm_path =
      std::filesystem::path(y.image).is_absolute()
          ? std::filesystem::path(y.image)
          : std::filesystem::path(yaml_path).parent_path() / y.image;
  RequireRegularFile(pgm_path.string(), "occupancy map image");
  std::ifstream pgm(pgm_path, std::ios::binary);
  const std::string pgm_name = pgm_path.string();
  const std::string magic = PgmToken(pgm);
  if (magic != "P5" && magic != "P2") {
    throw ParseError(pgm_name, 1, "magic", "'" + magic + "' is not a PGM (P5 or P2)");
  }
  const SourceLocation where{pgm_name, 1, "header"};
  const long long w = ParseInt(PgmToken(pgm), where), h = ParseInt(PgmToken(pgm), where);
  const long long max_value = ParseInt(PgmToken(pgm), where);
  if (w <= 0 || h <= 0 || w > 32768 || h > 32768 || max_value <= 0 || max_value > 255) {
    throw ParseError(pgm_name, 1, "header", "size or maximum out of range (8-bit PGM only)");
  }
  RosMap g;
  g.origin_x_m = y.origin_x;
  g.origin_y_m = y.origin_y;
  g.resolution_m = y.resolution;
  g.width = static_cast<int>(w);
  g.height = static_cast<int>(h);
  g.occupied.assign(static_cast<std::size_t>(w * h), false);
  for (long long row = 0; row < h; ++row) {
    for (long long col = 0; col < w; ++col) {
      int v;
      if (magic == "P5") {
        v = pgm.get();
        if (v == EOF) throw ParseError(pgm_name, 1, "pixels", "truncated image data");
      } else {
        const std::string t = PgmToken(pgm);
        if (t.empty()) throw ParseError(pgm_name, 1, "pixels", "truncated image data");
        v = static_cast<int>(ParseInt(t, SourceLocation{pgm_name, 1, "pixels"}));
      }
      double occ = (max_value - v) / static_cast<double>(max_value);
      if (y.negate) occ = 1.0 - occ;
      g.occupied[static_cast<std::size_t>((h - 1 - row) * w + col)] = occ > y.occupied_thresh;
    }
  }
  return g;
}

}  // namespace

void WriteRosMap(const OccupancyGrid& grid,
                 const std::string& pgm_path,
                 const std::string& yaml_path) {
  if (grid.empty()) throw InputError("WriteRosMap: the grid is empty (Build it first)");
  // Each file written whole to a temporary and renamed over the old one
  // (WriteFileAtomically): a kill mid-write leaves the previous map.
  std::ostringstream pgm;
  pgm << "P5\n# bcm occupancy grid, " << grid.resolution_m() << " m/pixel\n"
      << grid.width() << " " << grid.height() << "\n255\n";
  std::string row(static_cast<std::size_t>(grid.width()), '\0');
  for (int y = grid.height() - 1; y >= 0; --y) {
    for (int x = 0; x < grid.width(); ++x) {
      const CellState s = grid.State(x, y);
      row[x] = static_cast<char>(s == CellState::kOccupied ? 0 : s == CellState::kFree ? 254 : 205);
    }
    pgm.write(row.data(), static_cast<std::streamsize>(row.size()));
  }
  char buf[256];
  std::snprintf(buf,
                sizeof(buf),
                "image: %s\nresolution: %.6f\norigin: [%.6f, %.6f, 0.0]\nnegate: 0\n"
                "occupied_thresh: %.6f\nfree_thresh: %.6f\n",
                BaseName(pgm_path).c_str(),
                grid.resolution_m(),
                grid.origin_m().x(),
                grid.origin_m().y(),
                grid.options().occupied_threshold,
                grid.options().free_threshold);
  WriteFileAtomically(pgm_path, pgm.str());
  WriteFileAtomically(yaml_path, buf);
}

RosMap ReadRosMap(const std::string& yaml_path) {
  const RosMapYaml yaml = ReadYaml(yaml_path);
  return ReadPgm(yaml_path, yaml);
}

}  // namespace bcm::estimation
