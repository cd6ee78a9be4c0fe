#include "bcm/perception/pose/paf_decoder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"
#include "bcm/perception/pose/keypoint_layout.h"

namespace bcm::perception {
namespace {

// The limbs (indices into CocoLimbs()) in the order people are assembled:
// OpenPose's kinematic order, outward from the neck, redundant limbs last.
constexpr std::array<int, kNumCocoLimbs> kAssemblyOrder = {
    6, 10, 7, 8, 11, 12, 0, 1, 2, 3, 4, 5, 14, 15, 17, 16, 18, 9, 13};

// A read-only view of one channel (row-major, h rows of w values).
struct Grid {
  const float* data = nullptr;
  int w = 0;
  int h = 0;
  float At(int x, int y) const { return data[static_cast<std::size_t>(y) * w + x]; }
  // Bilinear interpolation, the point clamped into the grid.
  float Bilinear(double x, double y) const {
    x = std::clamp(x, 0.0, static_cast<double>(w - 1));
    y = std::clamp(y, 0.0, static_cast<double>(h - 1));
    const int x0 = std::min(static_cast<int>(x), w - 1);
    const int y0 = std::min(static_cast<int>(y), h - 1);
    const int x1 = std::min(x0 + 1, w - 1);
    const int y1 = std::min(y0 + 1, h - 1);
    const double fx = x - x0;
    const double fy = y - y0;
    const double top = (1 - fx) * At(x0, y0) + fx * At(x1, y0);
    const double bottom = (1 - fx) * At(x0, y1) + fx * At(x1, y1);
    return static_cast<float>((1 - fy) * top + fy * bottom);
  }
};

struct Peak {
  Eigen::Vector2d cell;  // refined position, working-grid cells
  double value = 0.0;
  int part = 0;
};

struct Connection {
  int a = 0;  // index into the peaks of limb.from
  int b = 0;  // index into the peaks of limb.to
  double score = 0.0;
};

// Offset of the vertex of the parabola through (-1, l), (0, c), (1, r);
// the log of the values when all are positive (exact for a Gaussian).
double VertexOffset(double l, double c, double r) {
  if (l > 0.0 && c > 0.0 && r > 0.0) {
    l = std::log(l);
    c = std::log(c);
    r = std::log(r);
  }
  const double denominator = l - 2.0 * c + r;
  if (!(denominator < 0.0)) return 0.0;  // flat: keep the cell centre
  return std::clamp(0.5 * (l - r) / denominator, -0.5, 0.5);
}

// Local maxima over a (2 radius + 1)^2 window: radius 1 at map resolution,
// upsample_factor when upsampled, so that the window covers the same image
// area (bicubic interpolation can add a second, spurious maximum within one
// map cell of a peak, at the image border where the border is replicated).
std::vector<Peak> FindPeaks(const Grid& g, int part, int radius, const PafDecoder::Options& o) {
  std::vector<Peak> peaks;
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < g.w; ++x) {
      const float v = g.At(x, y);
      if (!(v > o.peak_threshold)) continue;
      bool is_max = true;
      for (int dy = -radius; dy <= radius && is_max; ++dy) {
        for (int dx = -radius; dx <= radius; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const int nx = x + dx;
          const int ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= g.w || ny >= g.h) continue;
          const float n = g.At(nx, ny);
          // Plateaus: the first cell in raster order wins.
          const bool earlier = dy < 0 || (dy == 0 && dx < 0);
          if (n > v || (earlier && n == v)) {
            is_max = false;
            break;
          }
        }
      }
      if (!is_max) continue;
      Peak p;
      p.part = part;
      p.value = v;
      p.cell = Eigen::Vector2d(x, y);
      if (o.refine_peaks) {
        if (x > 0 && x + 1 < g.w) p.cell.x() += VertexOffset(g.At(x - 1, y), v, g.At(x + 1, y));
        if (y > 0 && y + 1 < g.h) p.cell.y() += VertexOffset(g.At(x, y - 1), v, g.At(x, y + 1));
      }
      peaks.push_back(p);
    }
  }
  return peaks;
}

struct Person {
  std::array<int, kNumCoco18> peak{};  // index into the part's peaks, -1 = none
  double score = 0.0;
  int count = 0;
  Person() { peak.fill(-1); }
};

using PeaksPerPart = std::array<std::vector<Peak>, kNumCoco18>;

Grid MapGrid(const PoseMaps& maps, const MapChannel& m) {
  return Grid{m.data(), maps.width(), maps.height()};
}

// Joints. With upsampling, each confidence map is resized (bicubic;
// cv::resize aligns cell centres as the grid convention says) into one
// reused buffer, its peaks found there and converted back to map cells:
// upsampled cell u is map cell (u + 0.5) / f - 0.5. The PAFs are not
// upsampled: Eq. (7) samples them by bilinear interpolation anyway.
PeaksPerPart FindJoints(const PoseMaps& maps, const PafDecoder::Options& o) {
  const int f = o.upsample_factor;
  const int w = maps.width();
  const int h = maps.height();
  PeaksPerPart peaks;
  cv::Mat upsampled;
  for (int j = 0; j < kNumCoco18; ++j) {
    const MapChannel& m = maps.heatmaps[j];
    if (f == 1) {
      peaks[j] = FindPeaks(MapGrid(maps, m), j, 1, o);
    } else {
      const cv::Mat src(h, w, CV_32F, const_cast<float*>(m.data()));
      cv::resize(src, upsampled, cv::Size(w * f, h * f), 0, 0, cv::INTER_CUBIC);
      peaks[j] = FindPeaks(Grid{upsampled.ptr<float>(), w * f, h * f}, j, f, o);
      for (Peak& p : peaks[j]) p.cell = (p.cell.array() + 0.5) / f - 0.5;
    }
  }
  return peaks;
}

// Every pair of peaks (pa[a], pb[b]) whose PAF line integral (Eqs. 7-8),
// plus the limb-length prior, passes the candidate tests, in (a, b) order.
void FindLimbCandidates(const PoseMaps& maps,
                        const Limb& limb,
                        const std::vector<Peak>& pa,
                        const std::vector<Peak>& pb,
                        const PafDecoder::Options& o,
                        std::vector<Connection>* candidates) {
  const double image_height_px = maps.height() * maps.stride_px;
  const Grid lx = MapGrid(maps, maps.pafs[limb.paf_x_channel]);
  const Grid ly = MapGrid(maps, maps.pafs[limb.paf_y_channel]);
  candidates->clear();
  for (int a = 0; a < static_cast<int>(pa.size()); ++a) {
    for (int b = 0; b < static_cast<int>(pb.size()); ++b) {
      const Eigen::Vector2d d = pb[b].cell - pa[a].cell;
      const double norm = d.norm();
      if (norm < 1e-9) continue;
      const Eigen::Vector2d v = d / norm;
      double sum = 0.0;
      int positive = 0;
      for (int k = 0; k < o.num_samples; ++k) {
        const double u = static_cast<double>(k) / (o.num_samples - 1);
        const Eigen::Vector2d p = pa[a].cell + u * d;
        const double dot = lx.Bilinear(p.x(), p.y()) * v.x() + ly.Bilinear(p.x(), p.y()) * v.y();
        sum += dot;
        positive += dot > o.paf_sample_threshold ? 1 : 0;
      }
      const double length_px = norm * maps.stride_px;
      const double prior = std::min(o.max_limb_fraction * image_height_px / length_px - 1.0, 0.0);
      const double score = sum / o.num_samples + prior;
      if (positive >= o.min_positive_fraction * o.num_samples && score > 0.0) {
        candidates->push_back(Connection{a, b, score});
      }
    }
  }
}

// Greedy bipartite matching, best score first (ties in candidate order),
// each peak used at most once; sorts `candidates`.
std::vector<Connection> MatchLimbCandidates(std::vector<Connection>* candidates,
                                            std::size_t num_from,
                                            std::size_t num_to) {
  std::stable_sort(candidates->begin(),
                   candidates->end(),
                   [](const Connection& x, const Connection& y) { return x.score > y.score; });
  std::vector<Connection> connections;
  std::vector<bool> used_a(num_from, false);
  std::vector<bool> used_b(num_to, false);
  const std::size_t max_connections = std::min(num_from, num_to);
  for (const Connection& k : *candidates) {
    if (used_a[k.a] || used_b[k.b]) continue;
    used_a[k.a] = used_b[k.b] = true;
    connections.push_back(k);
    if (connections.size() == max_connections) break;
  }
  return connections;
}

// Adds the limb k (joint ja -> jb) to the people: starts a person when no
// one holds either end (unless the limb only confirms), merges two disjoint
// people it links, or attaches its free end to the person holding the other.
void AddLimbToPeople(const Limb& limb,
                     const Connection& k,
                     const PeaksPerPart& peaks,
                     std::vector<Person>* people) {
  const int ja = static_cast<int>(limb.from);
  const int jb = static_cast<int>(limb.to);
  const double gain_b = peaks[jb][k.b].value + k.score;
  int found[2] = {-1, -1};
  int num_found = 0;
  for (int i = 0; i < static_cast<int>(people->size()) && num_found < 2; ++i) {
    if ((*people)[i].peak[ja] == k.a || (*people)[i].peak[jb] == k.b) found[num_found++] = i;
  }
  if (num_found == 0) {
    if (IsRedundantLimb(limb)) return;
    Person p;
    p.peak[ja] = k.a;
    p.peak[jb] = k.b;
    p.count = 2;
    p.score = peaks[ja][k.a].value + gain_b;
    people->push_back(p);
    return;
  }
  if (num_found == 2) {
    Person& p1 = (*people)[found[0]];
    const Person& p2 = (*people)[found[1]];
    bool disjoint = true;
    for (int j = 0; j < kNumCoco18; ++j) {
      if (p1.peak[j] >= 0 && p2.peak[j] >= 0) disjoint = false;
    }
    if (disjoint) {
      for (int j = 0; j < kNumCoco18; ++j) {
        if (p2.peak[j] >= 0) p1.peak[j] = p2.peak[j];
      }
      p1.count += p2.count;
      p1.score += p2.score + k.score;
      people->erase(people->begin() + found[1]);
      return;
    }
  }
  // One person holds one end (or two overlapping people: the first):
  // attach the other end where that keypoint is still free.
  Person& p = (*people)[found[0]];
  if (p.peak[ja] == k.a && p.peak[jb] < 0) {
    p.peak[jb] = k.b;
    p.count += 1;
    p.score += gain_b;
  } else if (p.peak[jb] == k.b && p.peak[ja] < 0) {
    p.peak[ja] = k.a;
    p.count += 1;
    p.score += peaks[ja][k.a].value + k.score;
  }
}

// Assembly: limbs sharing joints make people, in kAssemblyOrder.
std::vector<Person> AssemblePeople(
    const std::array<std::vector<Connection>, kNumCocoLimbs>& connections,
    const PeaksPerPart& peaks) {
  const auto& limbs = CocoLimbs();
  std::vector<Person> people;
  for (int c : kAssemblyOrder) {
    for (const Connection& k : connections[c]) AddLimbToPeople(limbs[c], k, peaks, &people);
  }
  return people;
}

}  // namespace

bool PafDecoder::Options::IsValid(std::string* why) const {
  OptionCheck check(why);
  check.InRange("upsample_factor", upsample_factor, 1, 16, "[1, 16]");
  check.InOpenRange("peak_threshold", peak_threshold, 0.0, 1.0, "(0, 1)");
  check.InRange("num_samples", num_samples, 2, 100, "[2, 100]");
  check.InRightOpenRange("paf_sample_threshold", paf_sample_threshold, 0.0, 1.0, "[0, 1)");
  check.InLeftOpenRange("min_positive_fraction", min_positive_fraction, 0.0, 1.0, "(0, 1]");
  check.InLeftOpenRange("max_limb_fraction", max_limb_fraction, 0.0, 10.0, "(0, 10]");
  check.InRange("min_parts", min_parts, 1, kNumCoco18, "[1, " + std::to_string(kNumCoco18) + "]");
  check.InRightOpenRange("min_mean_score", min_mean_score, 0.0, 10.0, "[0, 10)");
  return check.ok();
}

std::string PafDecoder::Result::BriefReport() const {
  std::ostringstream out;
  out << "PafDecoder: " << people.size() << " people, " << num_peaks << " peaks, "
      << num_limb_candidates << " limb candidates, " << num_limbs << " limbs, "
      << num_people_removed << " people removed";
  return out.str();
}

PafDecoder::PafDecoder(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "PafDecoder::Options: ");
}

PafDecoder::Result PafDecoder::Decode(const PoseMaps& maps) const {
  ValidatePoseMaps(maps, "PafDecoder::Decode");
  const Options& o = options_;
  Result result;
  const PeaksPerPart peaks = FindJoints(maps, o);
  for (const std::vector<Peak>& part_peaks : peaks) {
    result.num_peaks += static_cast<int>(part_peaks.size());
  }

  // Limb scores (Eqs. 7-8) and greedy matching per limb type.
  const auto& limbs = CocoLimbs();
  std::array<std::vector<Connection>, kNumCocoLimbs> connections;
  std::vector<Connection> candidates;
  for (int c = 0; c < kNumCocoLimbs; ++c) {
    const Limb& limb = limbs[c];
    const auto& pa = peaks[static_cast<int>(limb.from)];
    const auto& pb = peaks[static_cast<int>(limb.to)];
    if (pa.empty() || pb.empty()) continue;
    FindLimbCandidates(maps, limb, pa, pb, o, &candidates);
    result.num_limb_candidates += static_cast<int>(candidates.size());
    connections[c] = MatchLimbCandidates(&candidates, pa.size(), pb.size());
    result.num_limbs += static_cast<int>(connections[c].size());
  }

  for (const Person& p : AssemblePeople(connections, peaks)) {
    if (p.count < o.min_parts || p.score / p.count < o.min_mean_score) {
      ++result.num_people_removed;
      continue;
    }
    Skeleton2D s;
    for (int j = 0; j < kNumCoco18; ++j) {
      if (p.peak[j] < 0) continue;
      const Peak& q = peaks[j][p.peak[j]];
      // A peak value is > peak_threshold > 0, so the keypoint is present.
      s.keypoints[j] = Keypoint2D{maps.CellToPixel(q.cell), std::min(q.value, 1.0)};
    }
    result.people.push_back(s);
    result.scores.push_back(p.score);
  }
  return result;
}

}  // namespace bcm::perception
