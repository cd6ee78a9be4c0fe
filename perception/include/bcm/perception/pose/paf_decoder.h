// Part-affinity-field decoding (paper Sec. 2.1, Eqs. 7-8): from the
// confidence maps and PAFs of an OpenPose-style network to people.
//
//  1. Joints: non-maximum suppression of each confidence map S_j (3 x 3
//     map cells, value > peak_threshold), each peak refined to sub-cell
//     precision by a parabola through the log of the three values along x
//     and along y (exact for the Gaussian peaks of Eq. 3; a plain parabola
//     when a neighbour is <= 0).
//  2. Limbs: for limb c (joints j1 -> j2) and every candidate pair d1, d2,
//     E = integral_0^1 L_c(p(u)) . (d2 - d1)/||d2 - d1|| du with
//     p(u) = (1 - u) d1 + u d2 (Eqs. 7-8), sampled at num_samples points
//     (bilinear interpolation of L_c). A pair is a candidate if at least
//     min_positive_fraction of the samples exceed paf_sample_threshold and
//     E + prior > 0, where prior = min(max_limb_fraction * H / ||d2 - d1|| - 1, 0)
//     penalises limbs longer than max_limb_fraction of the image height H.
//  3. Matching: greedy bipartite matching per limb type, best score first,
//     each joint used at most once per limb type.
//  4. People: limbs sharing a joint are joined (two partial people are
//     merged when a limb links them and they share no keypoint type); the
//     shoulder-ear limbs only confirm. People with fewer than min_parts
//     keypoints or a mean score (peak values + limb scores, per keypoint)
//     below min_mean_score are removed and counted.
//
// Optionally each confidence map is first upsampled by `upsample_factor`
// with bicubic interpolation (as OpenPose does before NMS; the NMS window
// then spans the same 3 x 3 map cells); the PAFs are always sampled at map
// resolution (bilinear). The default decodes at map resolution, relying on
// the sub-cell refinement: as accurate on rendered maps and far cheaper.
//
// Pipeline: PoseNetwork / PafRenderer -> PoseMaps -> PafDecoder -> people.
//
//   bcm::perception::PafDecoder decoder(bcm::perception::PafDecoder::Options{});
//   bcm::perception::PafDecoder::Result r = decoder.Decode(maps);
//   for (const Skeleton2D& person : r.people) { ... image pixels ... }
#ifndef BCM_PERCEPTION_POSE_PAF_DECODER_H_
#define BCM_PERCEPTION_POSE_PAF_DECODER_H_

#include <string>
#include <vector>

#include "bcm/perception/pose/pose_maps.h"
#include "bcm/perception/skeleton.h"

namespace bcm::perception {

class PafDecoder {
 public:
  struct Options {
    // Confidence maps are upsampled by this integer factor (bicubic) before
    // NMS; 1 = no upsampling. Range [1, 16].
    int upsample_factor = 1;
    // A confidence-map value must exceed this to be a joint. Range (0, 1).
    double peak_threshold = 0.1;
    // Sub-cell peak refinement (log-parabola fit) on or off.
    bool refine_peaks = true;
    // Points sampled along p(u), u = 0 .. 1 inclusive. Range [2, 100].
    int num_samples = 10;
    // A sample of L_c . v counts as positive above this. Range [0, 1).
    double paf_sample_threshold = 0.05;
    // Minimum fraction of positive samples for a limb candidate. Range (0, 1].
    double min_positive_fraction = 0.8;
    // Distance prior: limbs longer than this fraction of the image height are
    // penalised. Range (0, 10].
    double max_limb_fraction = 0.5;
    // Minimum number of keypoints of a person. Range [1, 18].
    int min_parts = 4;
    // Minimum mean score per keypoint of a person. Range [0, 10).
    double min_mean_score = 0.4;

    bool IsValid(std::string* why) const;
  };

  struct Result {
    // People in image pixels (PoseMaps::CellToPixel of the refined peaks);
    // keypoint confidence = the confidence-map value at the peak, capped at 1
    // (network maps overshoot 1 slightly).
    std::vector<Skeleton2D> people;
    // Per person: peak values + limb scores over its keypoints (the quantity
    // compared with min_mean_score, before dividing).
    std::vector<double> scores;
    int num_peaks = 0;            // joints found by NMS, all types
    int num_limb_candidates = 0;  // pairs that passed the PAF tests
    int num_limbs = 0;            // pairs kept by the matching
    int num_people_removed = 0;   // too few parts or too low a score
    std::string BriefReport() const;
  };

  // Throws std::invalid_argument if !options.IsValid().
  explicit PafDecoder(const Options& options);

  // Throws InputError (ValidatePoseMaps) before any work for maps of the
  // wrong count or shape, or with a non-finite value.
  [[nodiscard]] Result Decode(const PoseMaps& maps) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_POSE_PAF_DECODER_H_
