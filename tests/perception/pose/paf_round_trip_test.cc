// Render -> decode round trips (paper Eqs. 3-8) on random scenes of 1-8
// people at the shared network's output resolution (54 x 46 cells, stride 8,
// i.e. a 432 x 368 image).
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "bcm/perception/pose/keypoint_layout.h"
#include "bcm/perception/pose/paf_decoder.h"
#include "bcm/perception/pose/paf_render.h"

namespace bcm::perception {
namespace {

constexpr double kImageWidth = 432.0;
constexpr double kImageHeight = 368.0;

// Parent of each keypoint in the kinematic tree rooted at the neck.
constexpr int kParent[kNumCoco18] = {1, -1, 1, 2, 3, 1, 5, 6, 1, 8, 9, 1, 11, 12, 0, 0, 14, 15};

// A standing person facing the camera, in units of body height, neck at 0
// (the person's right side on the image's left).
constexpr double kTemplate[kNumCoco18][2] = {{0.0, -0.10},
                                             {0.0, 0.0},
                                             {-0.11, 0.01},
                                             {-0.15, 0.17},
                                             {-0.16, 0.32},
                                             {0.11, 0.01},
                                             {0.15, 0.17},
                                             {0.16, 0.32},
                                             {-0.07, 0.33},
                                             {-0.08, 0.57},
                                             {-0.08, 0.80},
                                             {0.07, 0.33},
                                             {0.08, 0.57},
                                             {0.08, 0.80},
                                             {-0.03, -0.12},
                                             {0.03, -0.12},
                                             {-0.07, -0.11},
                                             {0.07, -0.11}};

bool InImage(const Eigen::Vector2d& p) {
  return p.x() >= 0 && p.y() >= 0 && p.x() <= kImageWidth - 1 && p.y() <= kImageHeight - 1;
}

// One random person: scale, position (the neck inside the image, the rest
// possibly outside), a small rotation, jittered joints, arm and leg poses,
// and occluded limb ends (a missing joint takes its subtree with it; the
// neck is never missing, as a decoder needs it to join the parts).
Skeleton2D RandomPerson(std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double height = 110.0 + 200.0 * unit(*rng);
  const Eigen::Vector2d neck(kImageWidth * unit(*rng), kImageHeight * (0.05 + 0.9 * unit(*rng)));
  const double angle = (unit(*rng) - 0.5) * 0.5;
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(angle).toRotationMatrix();
  std::normal_distribution<double> jitter(0.0, 0.02);
  std::array<Eigen::Vector2d, kNumCoco18> local;
  for (int j = 0; j < kNumCoco18; ++j) {
    local[j] = Eigen::Vector2d(kTemplate[j][0], kTemplate[j][1]);
    if (j != 1) local[j] += Eigen::Vector2d(jitter(*rng), jitter(*rng));
  }
  // Raise an arm now and then (waving), bend the legs (sitting) sometimes.
  if (unit(*rng) < 0.3) {
    const int side = unit(*rng) < 0.5 ? 0 : 1;
    const int elbow = side == 0 ? 3 : 6;
    const double sx = side == 0 ? -1.0 : 1.0;
    local[elbow] = local[elbow - 1] + Eigen::Vector2d(sx * 0.12, -0.08);
    local[elbow + 1] = local[elbow] + Eigen::Vector2d(sx * 0.02, -0.15);
  }
  if (unit(*rng) < 0.25) {
    for (int knee : {9, 12}) {
      local[knee] = local[knee - 1] + Eigen::Vector2d(0.04 * (knee == 9 ? -1 : 1), 0.12);
      local[knee + 1] = local[knee] + Eigen::Vector2d(0.0, 0.22);
    }
  }
  Skeleton2D s;
  std::array<bool, kNumCoco18> missing{};
  for (int j = 0; j < kNumCoco18; ++j) {
    if (j != 1 && unit(*rng) < 0.06) missing[j] = true;
    if (kParent[j] >= 0 && missing[kParent[j]]) missing[j] = true;  // parents come first
  }
  for (int j = 0; j < kNumCoco18; ++j) {
    if (missing[j]) continue;
    s.keypoints[j] = Keypoint2D{neck + R * (height * local[j]), 0.5 + 0.5 * unit(*rng)};
  }
  return s;
}

// The keypoints a decoder can recover: present, inside the image, and joined
// to the neck by present in-image keypoints (limb tree or shoulder-ear).
std::array<bool, kNumCoco18> Recoverable(const Skeleton2D& s) {
  std::array<bool, kNumCoco18> ok{};
  auto visible = [&](int j) { return s.keypoints[j].IsPresent() && InImage(s.keypoints[j].p); };
  ok[1] = visible(1);
  for (int j = 0; j < kNumCoco18; ++j) {  // parents have smaller indices, except eyes/ears
    if (j != 1 && kParent[j] >= 0) ok[j] = visible(j) && ok[kParent[j]];
  }
  for (int j : {14, 15, 16, 17}) ok[j] = visible(j) && ok[kParent[j]];
  if (!ok[16] && visible(16) && ok[2]) ok[16] = true;
  if (!ok[17] && visible(17) && ok[5]) ok[17] = true;
  return ok;
}

// A scene of n people in which no two recoverable keypoints of one type
// (from different people) are closer than 3 map cells: closer ones merge
// into one confidence-map peak for any decoder.
std::vector<Skeleton2D> RandomScene(int n, std::mt19937* rng) {
  for (int attempt = 0;; ++attempt) {
    std::vector<Skeleton2D> people;
    for (int tries = 0; static_cast<int>(people.size()) < n && tries < 200; ++tries) {
      Skeleton2D candidate = RandomPerson(rng);
      const auto ok = Recoverable(candidate);
      if (std::count(ok.begin(), ok.end(), true) < 6) continue;
      bool clash = false;
      for (const Skeleton2D& other : people) {
        for (int j = 0; j < kNumCoco18 && !clash; ++j) {
          if (candidate.IsPresent(static_cast<Coco18>(j)) &&
              other.IsPresent(static_cast<Coco18>(j)) &&
              (candidate.keypoints[j].p - other.keypoints[j].p).norm() < 24.0) {
            clash = true;
          }
        }
      }
      if (!clash) people.push_back(candidate);
    }
    if (static_cast<int>(people.size()) == n) return people;
  }
}

struct Score {
  int expected = 0;  // recoverable ground-truth keypoints
  int correct = 0;   // of those, decoded within the PCK radius
  int false_people = 0;
  int scenes_with_overlap = 0;
};

bool BoxesOverlap(const Skeleton2D& a, const Skeleton2D& b) {
  Eigen::Vector4d ba, bb;
  if (!BoundingBox(a, &ba) || !BoundingBox(b, &bb)) return false;
  return ba[0] <= bb[2] && bb[0] <= ba[2] && ba[1] <= bb[3] && bb[1] <= ba[3];
}

// Each decoded person is matched to the ground-truth person with which it
// shares the most keypoints within the radius (each ground truth at most
// once); an unmatched decoded person is a false person.
void ScoreScene(const std::vector<Skeleton2D>& truth,
                const std::vector<Skeleton2D>& decoded,
                double radius,
                Score* score) {
  std::vector<bool> taken(truth.size(), false);
  std::vector<int> match_of_truth(truth.size(), -1);
  for (std::size_t d = 0; d < decoded.size(); ++d) {
    int best = -1;
    int best_hits = 0;
    for (std::size_t t = 0; t < truth.size(); ++t) {
      if (taken[t]) continue;
      int hits = 0;
      for (int j = 0; j < kNumCoco18; ++j) {
        if (decoded[d].keypoints[j].IsPresent() && truth[t].keypoints[j].IsPresent() &&
            (decoded[d].keypoints[j].p - truth[t].keypoints[j].p).norm() <= radius) {
          ++hits;
        }
      }
      if (hits > best_hits) {
        best_hits = hits;
        best = static_cast<int>(t);
      }
    }
    if (best < 0) {
      ++score->false_people;
      continue;
    }
    taken[best] = true;
    match_of_truth[best] = static_cast<int>(d);
  }
  for (std::size_t t = 0; t < truth.size(); ++t) {
    const auto ok = Recoverable(truth[t]);
    for (int j = 0; j < kNumCoco18; ++j) {
      if (!ok[j]) continue;
      ++score->expected;
      const int d = match_of_truth[t];
      if (d >= 0 && decoded[d].keypoints[j].IsPresent() &&
          (decoded[d].keypoints[j].p - truth[t].keypoints[j].p).norm() <= radius) {
        ++score->correct;
      }
    }
  }
}

Score RunScenes(const PafDecoder::Options& options, int num_scenes, int max_people, unsigned seed) {
  std::mt19937 rng(seed);
  const PafRenderer renderer{PafRenderer::Options{}};
  const PafDecoder decoder(options);
  const double radius = 0.05 * std::hypot(kImageWidth, kImageHeight);
  Score score;
  for (int i = 0; i < num_scenes; ++i) {
    const int n = 1 + i % max_people;
    const std::vector<Skeleton2D> truth = RandomScene(n, &rng);
    bool overlap = false;
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) overlap = overlap || BoxesOverlap(truth[a], truth[b]);
    }
    score.scenes_with_overlap += overlap ? 1 : 0;
    const PafDecoder::Result result = decoder.Decode(renderer.Render(truth));
    const int before = score.false_people;
    ScoreScene(truth, result.people, radius, &score);
    if (score.false_people != before) {
      ADD_FAILURE() << "scene " << i << " (" << n << " people): " << result.BriefReport();
    }
  }
  return score;
}

TEST(PafRoundTrip, RandomScenesAtMapResolution) {
  const Score s = RunScenes(PafDecoder::Options{}, 300, 8, 12345);
  const double pck = static_cast<double>(s.correct) / s.expected;
  std::printf(
      "map resolution: PCK@0.05 %.4f (%d of %d keypoints), %d false people, "
      "%d of 300 scenes with overlapping people\n",
      pck,
      s.correct,
      s.expected,
      s.false_people,
      s.scenes_with_overlap);
  EXPECT_GE(pck, 0.99);
  EXPECT_EQ(s.false_people, 0);
  EXPECT_GT(s.scenes_with_overlap, 100);  // the scenes do test overlap
}

// The bicubic path (confidence maps upsampled to 432 x 368 before NMS), on
// fewer scenes (it is slower). Regression: before the NMS window grew with the factor, bicubic
// ringing at the replicated image border made a second neck peak that split
// a head from its body (a false person in about 1 scene in 20).
TEST(PafRoundTrip, RandomScenesUpsampledByEightBicubic) {
  PafDecoder::Options options;
  options.upsample_factor = 8;
  const Score s = RunScenes(options, 100, 8, 778);
  const double pck = static_cast<double>(s.correct) / s.expected;
  std::printf("upsampled x8: PCK@0.05 %.4f (%d of %d keypoints), %d false people\n",
              pck,
              s.correct,
              s.expected,
              s.false_people);
  EXPECT_GE(pck, 0.99);
  EXPECT_EQ(s.false_people, 0);
}

}  // namespace
}  // namespace bcm::perception
