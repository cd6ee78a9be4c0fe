#include "bcm/perception/pose/paf_render.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bcm/core/option_check.h"
#include "bcm/perception/pose/keypoint_layout.h"

namespace bcm::perception {

bool PafRenderer::Options::IsValid(std::string* why) const {
  return OptionCheck(why)
      .InRange("map_width", map_width, 1, 4096, "[1, 4096]")
      .InRange("map_height", map_height, 1, 4096, "[1, 4096]")
      .InLeftOpenRange("stride_px", stride_px, 0.0, 64.0, "(0, 64]")
      .InLeftOpenRange("sigma_px", sigma_px, 0.0, 1000.0, "(0, 1000]")
      .InLeftOpenRange("limb_width_px", limb_width_px, 0.0, 1000.0, "(0, 1000]")
      .ok();
}

PafRenderer::PafRenderer(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "PafRenderer::Options: ");
}

PoseMaps PafRenderer::Render(const std::vector<Skeleton2D>& people) const {
  for (std::size_t k = 0; k < people.size(); ++k) {
    ValidateSkeleton(people[k], "PafRenderer::Render: person " + std::to_string(k));
  }
  const Options& o = options_;
  const int w = o.map_width;
  const int h = o.map_height;
  PoseMaps maps;
  maps.stride_px = o.stride_px;
  auto pixel = [&](int x, int y) {
    return Eigen::Vector2d((x + 0.5) * o.stride_px - 0.5, (y + 0.5) * o.stride_px - 0.5);
  };

  // Eq. (3), max over people.
  const double inv_sigma2 = 1.0 / (o.sigma_px * o.sigma_px);
  for (int j = 0; j < kNumCoco18; ++j) {
    MapChannel s = MapChannel::Zero(h, w);
    for (const Skeleton2D& person : people) {
      const Keypoint2D& kp = person.keypoints[j];
      if (!kp.IsPresent()) continue;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const double d2 = (pixel(x, y) - kp.p).squaredNorm();
          s(y, x) = std::max(s(y, x), static_cast<float>(std::exp(-d2 * inv_sigma2)));
        }
      }
    }
    maps.heatmaps.push_back(std::move(s));
  }
  if (o.with_background) {
    MapChannel background = MapChannel::Ones(h, w);
    for (int j = 0; j < kNumCoco18; ++j) background = background.min(1.0f - maps.heatmaps[j]);
    maps.heatmaps.push_back(background.max(0.0f));
  }

  // Eqs. (4)-(6), averaged over the people whose limb covers a cell.
  for (const Limb& limb : CocoLimbs()) {
    MapChannel sum_x = MapChannel::Zero(h, w);
    MapChannel sum_y = MapChannel::Zero(h, w);
    MapChannel count = MapChannel::Zero(h, w);
    for (const Skeleton2D& person : people) {
      if (!person.IsPresent(limb.from) || !person.IsPresent(limb.to)) continue;
      const Eigen::Vector2d x1 = person[limb.from].p;
      const Eigen::Vector2d d = person[limb.to].p - x1;
      const double length = d.norm();
      if (length < 1e-9) continue;  // no direction to encode
      const Eigen::Vector2d v = d / length;
      const Eigen::Vector2d v_perp(-v.y(), v.x());
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const Eigen::Vector2d r = pixel(x, y) - x1;
          const double along = v.dot(r);
          if (along < 0.0 || along > length || std::abs(v_perp.dot(r)) > o.limb_width_px) continue;
          sum_x(y, x) += static_cast<float>(v.x());
          sum_y(y, x) += static_cast<float>(v.y());
          count(y, x) += 1.0f;
        }
      }
    }
    const MapChannel divisor = count.max(1.0f);
    maps.pafs.push_back(sum_x / divisor);
    maps.pafs.push_back(sum_y / divisor);
  }
  return maps;
}

}  // namespace bcm::perception
