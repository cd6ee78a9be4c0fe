// The output of an OpenPose-style network: confidence maps S_j and part
// affinity fields L_c (paper Sec. 2.1, Eqs. 1-2) on a grid `stride_px`
// times coarser than the network's input image.
//
// Pipeline: PoseNetwork (or PafRenderer, for ground truth) -> PoseMaps ->
// PafDecoder -> Skeleton2D people.
//
// Grid convention (OpenPose's and cv::resize's): the centre of map cell
// (column x, row y) lies at image pixel ((x + 0.5) * stride_px - 0.5,
// (y + 0.5) * stride_px - 0.5), pixel centres at integer coordinates.
//
//   bcm::perception::PoseMaps maps = PoseMapsFromChannels(blob, 57, 46, 54, 8.0);
//   float s_nose = maps.heatmaps[0](row, col);
//   float lx = maps.pafs[CocoLimbs()[c].paf_x_channel](row, col);
#ifndef BCM_PERCEPTION_POSE_POSE_MAPS_H_
#define BCM_PERCEPTION_POSE_POSE_MAPS_H_

#include <string>
#include <vector>

#include <Eigen/Core>

namespace bcm::perception {

// One map channel: rows = map height (y), columns = map width (x), row-major
// like the network's output.
using MapChannel = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct PoseMaps {
  // kNumCoco18 confidence maps in COCO-18 order, optionally followed by the
  // background map (kNumCocoHeatmaps = 19 in all).
  std::vector<MapChannel> heatmaps;
  // kNumCocoPafChannels = 38 PAF channels: limb c of CocoLimbs() at 2c (x)
  // and 2c+1 (y).
  std::vector<MapChannel> pafs;
  // Image pixels per map cell (8 for the shared network), > 0.
  double stride_px = 8.0;

  int width() const { return heatmaps.empty() ? 0 : static_cast<int>(heatmaps[0].cols()); }
  int height() const { return heatmaps.empty() ? 0 : static_cast<int>(heatmaps[0].rows()); }
  // Image pixel of the centre of map cell (x, y), and back.
  Eigen::Vector2d CellToPixel(const Eigen::Vector2d& cell) const {
    return (cell.array() + 0.5) * stride_px - 0.5;
  }
  Eigen::Vector2d PixelToCell(const Eigen::Vector2d& pixel) const {
    return (pixel.array() + 0.5) / stride_px - 0.5;
  }
};

// Throws InputError naming `where` and the rule if the maps are not
// decodable: 18 or 19 heatmaps, 38 PAF channels, all non-empty and of one
// shape, every value finite (the first non-finite one is named by channel,
// row and column), stride_px finite and > 0.
void ValidatePoseMaps(const PoseMaps& maps, const std::string& where);

// Maps from a network output blob laid out (channel, row, column), channels
// 0..18 heatmaps (18 keypoints + background) and 19..56 PAFs. Throws
// InputError unless channels == 57 and height, width > 0.
PoseMaps PoseMapsFromChannels(
    const float* data, int channels, int height, int width, double stride_px);

}  // namespace bcm::perception

#endif  // BCM_PERCEPTION_POSE_POSE_MAPS_H_
