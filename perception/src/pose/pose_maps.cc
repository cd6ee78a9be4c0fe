#include "bcm/perception/pose/pose_maps.h"

#include <cmath>
#include <sstream>

#include "bcm/core/error.h"
#include "bcm/perception/pose/keypoint_layout.h"

namespace bcm::perception {
namespace {

void CheckChannels(const std::vector<MapChannel>& channels,
                   const char* kind,
                   int rows,
                   int cols,
                   const std::string& where) {
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const MapChannel& m = channels[c];
    if (m.rows() != rows || m.cols() != cols) {
      std::ostringstream out;
      out << where << ": " << kind << " channel " << c << " is " << m.cols() << " x " << m.rows()
          << " (width x height); every channel must be " << cols << " x " << rows
          << " like heatmap 0";
      throw InputError(out.str());
    }
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        if (!std::isfinite(m(y, x))) {
          std::ostringstream out;
          out << where << ": " << kind << " channel " << c << " has the non-finite value "
              << m(y, x) << " at row " << y << ", column " << x << "; maps must be finite";
          throw InputError(out.str());
        }
      }
    }
  }
}

}  // namespace

void ValidatePoseMaps(const PoseMaps& maps, const std::string& where) {
  const int nh = static_cast<int>(maps.heatmaps.size());
  if (nh != kNumCoco18 && nh != kNumCocoHeatmaps) {
    std::ostringstream out;
    out << where << ": " << nh << " heatmaps; expected " << kNumCoco18 << " (COCO-18) or "
        << kNumCocoHeatmaps << " (with background)";
    throw InputError(out.str());
  }
  if (static_cast<int>(maps.pafs.size()) != kNumCocoPafChannels) {
    std::ostringstream out;
    out << where << ": " << maps.pafs.size() << " PAF channels; expected " << kNumCocoPafChannels
        << " (x and y of " << kNumCocoLimbs << " limbs)";
    throw InputError(out.str());
  }
  if (!(std::isfinite(maps.stride_px) && maps.stride_px > 0.0)) {
    std::ostringstream out;
    out << where << ": stride_px " << maps.stride_px << " must be finite and > 0";
    throw InputError(out.str());
  }
  const int rows = static_cast<int>(maps.heatmaps[0].rows());
  const int cols = static_cast<int>(maps.heatmaps[0].cols());
  if (rows < 1 || cols < 1) {
    std::ostringstream out;
    out << where << ": heatmap 0 is empty (" << cols << " x " << rows << ")";
    throw InputError(out.str());
  }
  CheckChannels(maps.heatmaps, "heatmap", rows, cols, where);
  CheckChannels(maps.pafs, "PAF", rows, cols, where);
}

PoseMaps PoseMapsFromChannels(
    const float* data, int channels, int height, int width, double stride_px) {
  if (channels != kNumCocoHeatmaps + kNumCocoPafChannels || height < 1 || width < 1) {
    std::ostringstream out;
    out << "PoseMapsFromChannels: got " << channels << " channels of " << width << " x " << height
        << "; expected " << kNumCocoHeatmaps + kNumCocoPafChannels
        << " channels (19 heatmaps + 38 PAFs) of a non-empty size";
    throw InputError(out.str());
  }
  PoseMaps maps;
  maps.stride_px = stride_px;
  const std::size_t plane = static_cast<std::size_t>(height) * width;
  for (int c = 0; c < channels; ++c) {
    MapChannel m = Eigen::Map<const MapChannel>(data + c * plane, height, width);
    (c < kNumCocoHeatmaps ? maps.heatmaps : maps.pafs).push_back(std::move(m));
  }
  return maps;
}

}  // namespace bcm::perception
