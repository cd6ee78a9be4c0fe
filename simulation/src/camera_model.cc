#include "bcm/simulation/camera_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::simulation {
namespace {

using perception::Coco18;

bool IsFace(int k) {
  return k == static_cast<int>(Coco18::kNose) || k == static_cast<int>(Coco18::kREye) ||
         k == static_cast<int>(Coco18::kLEye) || k == static_cast<int>(Coco18::kREar) ||
         k == static_cast<int>(Coco18::kLEar);
}

void CheckSetup(const estimation::CameraSetup& s) {
  std::string why;
  OptionCheck check(&why, {"", " = "});
  check.Rule(s.width_px > 0, "width_px", s.width_px, "must be > 0");
  check.Rule(s.height_px > 0, "height_px", s.height_px, "must be > 0");
  check.Positive("fx_px", s.fx_px).Positive("fy_px", s.fy_px);
  check.Finite("cx_px", s.cx_px).Finite("cy_px", s.cy_px);
  check.Rule(s.T_base_camera.IsFinite(),
             "T_base_camera.theta",
             s.T_base_camera.theta(),
             "(pose) must be finite");
  check.NonNegative("height_m", s.height_m);
  if (!check.ok()) throw std::invalid_argument("CameraModel: CameraSetup." + why);
}

}  // namespace

bool CameraModel::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.NonNegative("pixel_noise_sd_px", pixel_noise_sd_px);
  check.InRightOpenRange("miss_probability", miss_probability, 0.0, 1.0, "[0, 1)");
  check.NonNegative("min_distance_m", min_distance_m);
  check.Rule(std::isfinite(max_distance_m) && max_distance_m > min_distance_m,
             "max_distance_m",
             max_distance_m,
             "must be finite and > min_distance_m");
  check.InLeftOpenRange("confidence_near", confidence_near, 0.0, 1.0, "(0, 1]");
  check.InLeftOpenRange("confidence_far", confidence_far, 0.0, 1.0, "(0, 1]");
  check.NonNegative("confidence_sd", confidence_sd);
  check.Positive("person_radius_m", person_radius_m);
  check.InRange("min_keypoints", min_keypoints, 1, perception::kNumCoco18, "[1, 18]");
  return check.ok();
}

CameraModel::CameraModel(const estimation::CameraSetup& setup) : CameraModel(setup, Options()) {}

CameraModel::CameraModel(const estimation::CameraSetup& setup, const Options& options)
    : setup_(setup), options_(options) {
  CheckSetup(setup_);
  ThrowIfInvalid<std::invalid_argument>(options_, "CameraModel::Options: ");
}

Eigen::Vector3d CameraModel::MapToCamera(const estimation::Pose2& T_map_base,
                                         const Eigen::Vector3d& p_map) const {
  const estimation::Pose2 T_map_camera = T_map_base * setup_.T_base_camera;
  // Floor-plane coordinates in the camera's yaw frame: x forward, y left.
  const Eigen::Vector2d p = T_map_camera.inverse() * Eigen::Vector2d(p_map.x(), p_map.y());
  const double up = p_map.z() - setup_.height_m;
  return {-p.y(), -up, p.x()};
}

bool CameraModel::Project(const Eigen::Vector3d& p_camera, Eigen::Vector2d* pixel) const {
  if (!(p_camera.z() > 0.01)) return false;
  const Eigen::Vector2d uv(setup_.fx_px * p_camera.x() / p_camera.z() + setup_.cx_px,
                           setup_.fy_px * p_camera.y() / p_camera.z() + setup_.cy_px);
  if (pixel != nullptr) *pixel = uv;
  // Pixel centres are at integer coordinates: the image spans
  // [-0.5, width - 0.5) x [-0.5, height - 0.5).
  return uv.x() >= -0.5 && uv.x() < setup_.width_px - 0.5 && uv.y() >= -0.5 &&
         uv.y() < setup_.height_px - 0.5;
}

estimation::CameraRecord CameraModel::Render(double t,
                                             const estimation::Pose2& T_map_base,
                                             const std::vector<PersonInView>& people,
                                             const Scene& occluders,
                                             std::mt19937_64& rng,
                                             std::vector<int>* ids) const {
  // Validate everything before drawing a random number or touching `ids`.
  if (!std::isfinite(t)) throw InputError("CameraModel::Render: t must be finite");
  if (!T_map_base.IsFinite()) throw InputError("CameraModel::Render: T_map_base must be finite");
  for (std::size_t n = 0; n < people.size(); ++n) {
    const PersonInView& p = people[n];
    const std::string where =
        "CameraModel::Render: people[" + std::to_string(n) + "] (id " + std::to_string(p.id) + ")";
    if (p.id < 0) throw InputError(where + ": id must be >= 0");
    if (!p.T_map_person.IsFinite()) throw InputError(where + ": T_map_person must be finite");
    for (int k = 0; k < perception::kNumCoco18; ++k) {
      if (!p.joints_person[k].allFinite()) {
        throw InputError(where + ": joint " +
                         std::string(perception::ToString(static_cast<Coco18>(k))) +
                         " must be finite");
      }
    }
  }

  const estimation::Pose2 T_map_camera = T_map_base * setup_.T_base_camera;
  const Eigen::Vector2d camera_xy = T_map_camera.translation();
  const Eigen::Vector3d camera_xyz(camera_xy.x(), camera_xy.y(), setup_.height_m);
  const Options& o = options_;
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  std::vector<double> distance(people.size());
  for (std::size_t n = 0; n < people.size(); ++n) {
    distance[n] = (people[n].T_map_person.translation() - camera_xy).norm();
  }

  estimation::CameraRecord record;
  record.t = t;
  std::vector<int> reported_ids;
  for (std::size_t n = 0; n < people.size(); ++n) {
    const PersonInView& person = people[n];
    const double d = distance[n];
    if (d < o.min_distance_m || d > o.max_distance_m) continue;
    const double along = (d - o.min_distance_m) / (o.max_distance_m - o.min_distance_m);
    const double base_confidence =
        o.confidence_near + along * (o.confidence_far - o.confidence_near);

    std::array<Eigen::Vector3d, perception::kNumCoco18> p_map;
    for (int k = 0; k < perception::kNumCoco18; ++k) {
      const Eigen::Vector3d& j = person.joints_person[k];
      const Eigen::Vector2d xy = person.T_map_person * Eigen::Vector2d(j.x(), j.y());
      p_map[k] = {xy.x(), xy.y(), j.z()};
    }
    const Eigen::Vector3d head_centre =
        0.5 * (p_map[static_cast<int>(Coco18::kREar)] + p_map[static_cast<int>(Coco18::kLEar)]);
    const Eigen::Vector3d to_camera = camera_xyz - head_centre;

    perception::Skeleton2D skeleton;
    int visible = 0;
    for (int k = 0; k < perception::kNumCoco18; ++k) {
      // Same draws for every keypoint, whatever happens to it.
      const double miss_draw = uniform(rng);
      const double nu = normal(rng), nv = normal(rng), nc = normal(rng);

      Eigen::Vector2d pixel;
      if (!Project(MapToCamera(T_map_base, p_map[k]), &pixel)) continue;
      if (miss_draw < o.miss_probability) continue;
      if (o.self_occlusion && IsFace(k) && (p_map[k] - head_centre).dot(to_camera) < 0.0) {
        continue;  // on the far side of the head
      }
      if (o.occlusion) {
        const Eigen::Vector2d joint_xy(p_map[k].x(), p_map[k].y());
        if (!occluders.LineOfSight(camera_xy, joint_xy, person.id)) continue;
        bool hidden = false;
        for (std::size_t m = 0; m < people.size() && !hidden; ++m) {
          if (m == n || people[m].id == person.id || distance[m] >= d) continue;
          hidden = DistanceToSegment(people[m].T_map_person.translation(), camera_xy, joint_xy) <
                   o.person_radius_m;
        }
        if (hidden) continue;
      }
      pixel += o.pixel_noise_sd_px * Eigen::Vector2d(nu, nv);
      if (pixel.x() < -0.5 || pixel.x() >= setup_.width_px - 0.5 || pixel.y() < -0.5 ||
          pixel.y() >= setup_.height_px - 0.5) {
        continue;  // noise pushed it out of the image
      }
      const double confidence = std::clamp(base_confidence + o.confidence_sd * nc, 0.05, 1.0);
      skeleton.Set(static_cast<Coco18>(k), pixel, confidence);
      ++visible;
    }
    if (visible < o.min_keypoints) continue;
    record.people.push_back(skeleton);
    reported_ids.push_back(person.id);
  }
  if (ids != nullptr) *ids = std::move(reported_ids);
  return record;
}

}  // namespace bcm::simulation
