// Ground-truth confidence maps and part affinity fields from skeletons
// (paper Sec. 2.1, Eqs. 3-6): the maps a perfect network would output, used
// by tests and benchmarks (render -> PafDecoder round trips) and by anyone
// training a network.
//
//  (3) S*_j(x) = max_k exp(-||x - x_{j,k}||^2 / sigma^2) (the paper's form:
//      sigma^2, not 2 sigma^2, in the denominator), max over people k;
//      the background map is max(0, 1 - max_j S*_j(x)).
//  (4) L*_c(x) = v = (x_{j2,k} - x_{j1,k}) / ||x_{j2,k} - x_{j1,k}|| for x on
//      limb c of person k, else 0; where limbs of several people cover x,
//      the average of their (non-zero) vectors.
//  (5) x is on the limb if 0 <= v . (x - x_{j1,k}) <= ||x_{j2,k} - x_{j1,k}||
//  (6) and |v_perp . (x - x_{j1,k})| <= sigma_l (limb_width_px).
// x runs over the map-cell centres in image pixels (PoseMaps' convention).
// A limb is drawn only when both its keypoints are present; keypoints outside
// the image still contribute their Gaussian tails, as in a real image.
//
// Pipeline: Skeleton2D people (ground truth) -> PafRenderer -> PoseMaps ->
// PafDecoder.
//
//   bcm::perception::PafRenderer renderer(bcm::perception::PafRenderer::Options{});
//   bcm::perception::PoseMaps maps = renderer.Render(people);  // 46 x 54, stride 8
#ifndef BCM_PERCEPTION_POSE_PAF_RENDER_H_
#define BCM_PERCEPTION_POSE_PAF_RENDER_H_

#include <string>
#include <vector>

#include "bcm/perception/pose/pose_maps.h"
#include "bcm/perception/skeleton.h"

namespace bcm::perception {

class PafRenderer {
 public:
  struct Options {
    // Map size in cells; the defaults are the shared network's output for
    // its 432 x 368 input. Range [1, 4096] each.
    int map_width = 54;
    int map_height = 46;
    // Image pixels per map cell. Range (0, 64].
    double stride_px = 8.0;
    // sigma of Eq. (3), image pixels. Range (0, 1000].
    double sigma_px = 7.0;
    // sigma_l of Eq. (6), half the limb width, image pixels. Range (0, 1000].
    double limb_width_px = 8.0;
    // Append the background map (19 heatmaps) or not (18).
    bool with_background = true;

    bool IsValid(std::string* why) const;
  };

  // Throws std::invalid_argument if !options.IsValid().
  explicit PafRenderer(const Options& options);

  // Throws InputError (ValidateSkeleton, naming the person index) if a
  // skeleton has non-finite coordinates or a confidence outside [0, 1].
  PoseMaps Render(const std::vector<Skeleton2D>& people) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_POSE_PAF_RENDER_H_
