#include "bcm/perception/hand/lma_features.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bcm/core/error.h"
#include "bcm/core/option_check.h"

namespace bcm::perception {
namespace {

constexpr std::string_view kFeatureNames[kNumLmaFeatures] = {
    "r_hand_r_shoulder_distance",
    "l_hand_l_shoulder_distance",
    "r_elbow_r_shoulder_distance",
    "l_elbow_l_shoulder_distance",
    "hand_hand_distance",
    "r_hand_head_distance",
    "l_hand_head_distance",
    "r_hand_r_hip_distance",
    "l_hand_l_hip_distance",
    "r_hand_velocity",
    "l_hand_velocity",
    "r_hand_acceleration",
    "l_hand_acceleration",
    "r_hand_jerk",
    "l_hand_jerk",
    "r_hip_jerk",
    "l_hip_jerk",
    "r_hand_height",
    "l_hand_height",
    "hands_shoulder_centre_ratio",
    "hands_head_area",
    "hands_hips_area",
};

constexpr std::string_view kFeatureUnits[kNumLmaFeatures] = {
    "w",     "w",     "w",     "w",     "w",     "w",     "w", "w", "w", "w/s", "w/s",
    "w/s^2", "w/s^2", "w/s^3", "w/s^3", "w/s^3", "w/s^3", "b", "b", "1", "w*b", "w*b",
};

using P = std::optional<Eigen::Vector2d>;

P Get(const Skeleton2D& s, Coco18 k) {
  if (!s.IsPresent(k)) return std::nullopt;
  return s[k].p;
}

P Mid(const P& a, const P& b) {
  if (!a || !b) return std::nullopt;
  return P(0.5 * (*a + *b));
}

P Head(const Skeleton2D& s) {
  if (s.IsPresent(Coco18::kNose)) return s[Coco18::kNose].p;
  return Mid(Get(s, Coco18::kREar), Get(s, Coco18::kLEar));
}

std::optional<double> ShoulderWidth(const Skeleton2D& s) {
  const P r = Get(s, Coco18::kRShoulder);
  const P l = Get(s, Coco18::kLShoulder);
  if (!r || !l) return std::nullopt;
  const double w = (*r - *l).norm();
  if (!(w > 0.0)) return std::nullopt;
  return w;
}

std::optional<double> BodyHeight(const Skeleton2D& s) {
  const P neck = Get(s, Coco18::kNeck);
  const P hips = Mid(Get(s, Coco18::kRHip), Get(s, Coco18::kLHip));
  if (!neck || !hips) return std::nullopt;
  const double b = (*neck - *hips).norm();
  if (!(b > 0.0)) return std::nullopt;
  return b;
}

std::optional<double> Distance(const P& a, const P& b, const std::optional<double>& scale) {
  if (!a || !b || !scale) return std::nullopt;
  return (*a - *b).norm() / *scale;
}

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Area of the convex hull of a few points (Andrew's monotone chain).
double HullArea(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0.0) --k;
    hull[k++] = pts[i - 1];
  }
  if (k > 0) --k;  // the last point repeats the first
  double twice = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % k];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * std::abs(twice);
}

// Magnitude of the order-th divided difference (order 1..3) of keypoint k
// over the last order+1 samples, divided by `scale`.
template <typename History>
std::optional<double> Derivative(const History& h,
                                 Coco18 k,
                                 int order,
                                 const std::optional<double>& scale) {
  if (!scale || static_cast<int>(h.size()) < order + 1) return std::nullopt;
  const std::size_t first = h.size() - (order + 1);
  std::vector<Eigen::Vector2d> d;
  std::vector<double> t;
  for (std::size_t i = first; i < h.size(); ++i) {
    if (!h[i].skeleton.IsPresent(k)) return std::nullopt;
    d.push_back(h[i].skeleton[k].p);
    t.push_back(h[i].t_s);
  }
  // Each pass: values at midpoints of the previous times.
  for (int pass = 0; pass < order; ++pass) {
    std::vector<Eigen::Vector2d> nd;
    std::vector<double> nt;
    for (std::size_t i = 1; i < d.size(); ++i) {
      nd.push_back((d[i] - d[i - 1]) / (t[i] - t[i - 1]));
      nt.push_back(0.5 * (t[i] + t[i - 1]));
    }
    d.swap(nd);
    t.swap(nt);
  }
  return d.back().norm() / *scale;
}

}  // namespace

std::string_view ToString(LmaFeature f) {
  const int i = static_cast<int>(f);
  BCM_CHECK(i >= 0 && i < kNumLmaFeatures, "LmaFeature value " << i);
  return kFeatureNames[i];
}

LmaFeature LmaFeatureFromString(std::string_view name) {
  for (int i = 0; i < kNumLmaFeatures; ++i) {
    if (kFeatureNames[i] == name) return static_cast<LmaFeature>(i);
  }
  std::string known;
  for (int i = 0; i < kNumLmaFeatures; ++i)
    known += (i ? ", " : "") + std::string(kFeatureNames[i]);
  throw InputError("unknown LMA feature '" + std::string(name) + "' (known: " + known + ")");
}

std::string_view UnitOf(LmaFeature f) {
  const int i = static_cast<int>(f);
  BCM_CHECK(i >= 0 && i < kNumLmaFeatures, "LmaFeature value " << i);
  return kFeatureUnits[i];
}

int LmaFrame::NumPresent() const {
  int n = 0;
  for (const auto& v : values) n += v ? 1 : 0;
  return n;
}

int LmaInterval::NumPresent() const {
  int n = 0;
  for (const auto& v : values) n += v ? 1 : 0;
  return n;
}

bool LmaFeatureExtractor::Options::IsValid(std::string* why) const {
  // The value prints as std::to_string writes it.
  return OptionCheck(why, {"", " = "})
      .Rule(max_step_s > 0.0 && std::isfinite(max_step_s),
            "max_step_s",
            std::to_string(max_step_s),
            "must be finite and > 0")
      .ok();
}

LmaFeatureExtractor::LmaFeatureExtractor() : LmaFeatureExtractor(Options{}) {}

LmaFeatureExtractor::LmaFeatureExtractor(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "LmaFeatureExtractor::Options: ");
}

void LmaFeatureExtractor::Reset() { history_.clear(); }

LmaFrame LmaFeatureExtractor::Add(double t_s, const Skeleton2D& skeleton) {
  if (!std::isfinite(t_s)) {
    std::ostringstream out;
    out << "LmaFeatureExtractor::Add: time " << t_s << " s is not finite";
    throw InputError(out.str());
  }
  if (!history_.empty() && !(t_s > history_.back().t_s)) {
    std::ostringstream out;
    out.precision(17);
    out << "LmaFeatureExtractor::Add: time " << t_s << " s is not after the previous frame's "
        << history_.back().t_s << " s (timestamps must strictly increase)";
    throw InputError(out.str());
  }
  std::ostringstream where;
  where.precision(17);
  where << "LmaFeatureExtractor::Add: skeleton at t = " << t_s << " s";
  ValidateSkeleton(skeleton, where.str());

  // State changes only from here on.
  if (!history_.empty() && t_s - history_.back().t_s > options_.max_step_s) history_.clear();
  history_.push_back(Sample{t_s, skeleton});
  while (history_.size() > 4) history_.pop_front();

  const Skeleton2D& s = skeleton;
  const std::optional<double> w = ShoulderWidth(s);
  const std::optional<double> b = BodyHeight(s);
  const P rh = Get(s, Coco18::kRWrist), lh = Get(s, Coco18::kLWrist);
  const P rs = Get(s, Coco18::kRShoulder), ls = Get(s, Coco18::kLShoulder);
  const P re = Get(s, Coco18::kRElbow), le = Get(s, Coco18::kLElbow);
  const P rhip = Get(s, Coco18::kRHip), lhip = Get(s, Coco18::kLHip);
  const P head = Head(s);
  const P hip_centre = Mid(rhip, lhip);
  const P shoulder_centre = Mid(rs, ls);

  LmaFrame frame;
  frame.t_s = t_s;
  auto set = [&frame](LmaFeature f, std::optional<double> v) {
    frame.values[static_cast<int>(f)] = v;
  };
  set(LmaFeature::kRHandRShoulderDistance, Distance(rh, rs, w));
  set(LmaFeature::kLHandLShoulderDistance, Distance(lh, ls, w));
  set(LmaFeature::kRElbowRShoulderDistance, Distance(re, rs, w));
  set(LmaFeature::kLElbowLShoulderDistance, Distance(le, ls, w));
  set(LmaFeature::kHandHandDistance, Distance(rh, lh, w));
  set(LmaFeature::kRHandHeadDistance, Distance(rh, head, w));
  set(LmaFeature::kLHandHeadDistance, Distance(lh, head, w));
  set(LmaFeature::kRHandRHipDistance, Distance(rh, rhip, w));
  set(LmaFeature::kLHandLHipDistance, Distance(lh, lhip, w));

  set(LmaFeature::kRHandVelocity, Derivative(history_, Coco18::kRWrist, 1, w));
  set(LmaFeature::kLHandVelocity, Derivative(history_, Coco18::kLWrist, 1, w));
  set(LmaFeature::kRHandAcceleration, Derivative(history_, Coco18::kRWrist, 2, w));
  set(LmaFeature::kLHandAcceleration, Derivative(history_, Coco18::kLWrist, 2, w));
  set(LmaFeature::kRHandJerk, Derivative(history_, Coco18::kRWrist, 3, w));
  set(LmaFeature::kLHandJerk, Derivative(history_, Coco18::kLWrist, 3, w));
  set(LmaFeature::kRHipJerk, Derivative(history_, Coco18::kRHip, 3, w));
  set(LmaFeature::kLHipJerk, Derivative(history_, Coco18::kLHip, 3, w));

  if (rh && hip_centre && b) set(LmaFeature::kRHandHeight, (hip_centre->y() - rh->y()) / *b);
  if (lh && hip_centre && b) set(LmaFeature::kLHandHeight, (hip_centre->y() - lh->y()) / *b);
  if (rh && lh && shoulder_centre) {
    const double dr = (*rh - *shoulder_centre).norm();
    const double dl = (*lh - *shoulder_centre).norm();
    if (dr + dl > 0.0) set(LmaFeature::kHandsShoulderCentreRatio, dr / (dr + dl));
  }
  if (rh && lh && head && w && b) {
    set(LmaFeature::kHandsHeadArea, HullArea({*rh, *lh, *head}) / (*w * *b));
  }
  if (rh && lh && rhip && lhip && w && b) {
    set(LmaFeature::kHandsHipsArea, HullArea({*rh, *lh, *rhip, *lhip}) / (*w * *b));
  }
  return frame;
}

std::vector<LmaFrame> ExtractLmaFeatures(const std::vector<double>& t_s,
                                         const std::vector<Skeleton2D>& skeletons,
                                         const LmaFeatureExtractor::Options& options) {
  if (t_s.size() != skeletons.size()) {
    throw InputError("ExtractLmaFeatures: " + std::to_string(t_s.size()) + " times but " +
                     std::to_string(skeletons.size()) + " skeletons (sizes must match)");
  }
  LmaFeatureExtractor extractor(options);
  std::vector<LmaFrame> frames;
  frames.reserve(t_s.size());
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    try {
      frames.push_back(extractor.Add(t_s[i], skeletons[i]));
    } catch (const InputError& e) {
      throw InputError("ExtractLmaFeatures: frame " + std::to_string(i) + ": " + e.what());
    }
  }
  return frames;
}

std::string_view ToString(IntervalStatus s) {
  switch (s) {
    case IntervalStatus::kOk:
      return "ok";
    case IntervalStatus::kTooEarly:
      return "too_early";
    case IntervalStatus::kGap:
      return "gap";
    case IntervalStatus::kNoFrame:
      return "no_frame";
  }
  BCM_CHECK(false, "IntervalStatus value " << static_cast<int>(s));
}

bool IntervalRecorder::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.Positive("interval_s", interval_s);
  check.AtLeast("num_samples", num_samples, 2);
  check.Positive("max_gap_s", max_gap_s);
  check.Rule(time_tolerance_s >= 0.0 && time_tolerance_s < interval_s / num_samples,
             "time_tolerance_s",
             time_tolerance_s,
             "must be >= 0 and below the sample spacing interval_s / num_samples");
  return check.ok();
}

IntervalRecorder::IntervalRecorder() : IntervalRecorder(Options{}) {}

IntervalRecorder::IntervalRecorder(const Options& options) : options_(options) {
  ThrowIfInvalid<std::invalid_argument>(options_, "IntervalRecorder::Options: ");
}

namespace {

void CheckTimes(const std::vector<LmaFrame>& frames, const char* where) {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (!std::isfinite(frames[i].t_s)) {
      std::ostringstream out;
      out << where << ": frame " << i << " time " << frames[i].t_s << " s is not finite";
      throw InputError(out.str());
    }
    if (i > 0 && !(frames[i].t_s > frames[i - 1].t_s)) {
      std::ostringstream out;
      out.precision(17);
      out << where << ": frame " << i << " time " << frames[i].t_s << " s is not after frame "
          << i - 1 << "'s " << frames[i - 1].t_s << " s (timestamps must strictly increase)";
      throw InputError(out.str());
    }
  }
}

IntervalResult RecordChecked(const IntervalRecorder::Options& o,
                             const std::vector<LmaFrame>& frames,
                             double t_end_s) {
  IntervalResult result;
  const int n = o.num_samples;
  const double tol = o.time_tolerance_s;
  std::ostringstream msg;
  msg.precision(10);
  if (frames.empty() || frames.back().t_s < t_end_s - tol) {
    result.status = IntervalStatus::kNoFrame;
    msg << "no frame at or after the interval end " << t_end_s << " s";
    result.message = msg.str();
    return result;
  }
  const double t_first = t_end_s - o.interval_s + o.interval_s / n;
  if (frames.front().t_s > t_first + tol) {
    result.status = IntervalStatus::kTooEarly;
    msg << "the stream starts at " << frames.front().t_s << " s, after the interval's first sample "
        << t_first << " s";
    result.message = msg.str();
    return result;
  }
  // Frames spanning [t_first, t_end]: lo = last frame at or before t_first.
  auto it_lo = std::upper_bound(
      frames.begin(), frames.end(), t_first + tol, [](double t, const LmaFrame& f) {
        return t < f.t_s;
      });
  std::size_t lo = static_cast<std::size_t>(it_lo - frames.begin()) - 1;
  auto it_hi = std::lower_bound(
      frames.begin(), frames.end(), t_end_s - tol, [](const LmaFrame& f, double t) {
        return f.t_s < t;
      });
  const std::size_t hi = static_cast<std::size_t>(it_hi - frames.begin());
  for (std::size_t i = lo + 1; i <= hi; ++i) {
    const double step = frames[i].t_s - frames[i - 1].t_s;
    if (step > o.max_gap_s) {
      result.status = IntervalStatus::kGap;
      msg << "a gap of " << step << " s between frames at " << frames[i - 1].t_s << " s and "
          << frames[i].t_s << " s exceeds max_gap_s = " << o.max_gap_s;
      result.message = msg.str();
      return result;
    }
  }
  LmaInterval interval;
  interval.t_end_s = t_end_s;
  std::array<bool, kNumLmaFeatures> ok;
  ok.fill(true);
  std::array<Eigen::VectorXd, kNumLmaFeatures> v;
  for (auto& x : v) x.resize(n);
  std::size_t j = lo;
  for (int i = 0; i < n; ++i) {
    const double ts = t_end_s - o.interval_s + (i + 1) * o.interval_s / n;
    while (j + 1 < frames.size() && frames[j + 1].t_s <= ts + tol) ++j;
    const LmaFrame& a = frames[j];
    const bool exact = std::abs(a.t_s - ts) <= tol;
    const LmaFrame* b = nullptr;
    if (!exact) {
      BCM_CHECK(j + 1 < frames.size(), "no frame after sample time " << ts);
      b = &frames[j + 1];
    }
    for (int f = 0; f < kNumLmaFeatures; ++f) {
      if (!ok[f]) continue;
      if (!a.values[f] || (b && !b->values[f])) {
        ok[f] = false;
        continue;
      }
      if (exact) {
        v[f][i] = *a.values[f];
      } else {
        const double u = (ts - a.t_s) / (b->t_s - a.t_s);
        v[f][i] = (1.0 - u) * *a.values[f] + u * *b->values[f];
      }
    }
  }
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (ok[f]) interval.values[f] = std::move(v[f]);
  }
  result.interval = std::move(interval);
  return result;
}

}  // namespace

IntervalResult IntervalRecorder::Record(const std::vector<LmaFrame>& frames, double t_end_s) const {
  if (!std::isfinite(t_end_s)) {
    std::ostringstream out;
    out << "IntervalRecorder::Record: t_end_s = " << t_end_s << " is not finite";
    throw InputError(out.str());
  }
  CheckTimes(frames, "IntervalRecorder::Record");
  return RecordChecked(options_, frames, t_end_s);
}

std::vector<IntervalResult> IntervalRecorder::RecordSliding(
    const std::vector<LmaFrame>& frames) const {
  CheckTimes(frames, "IntervalRecorder::RecordSliding");
  std::vector<IntervalResult> out;
  out.reserve(frames.size());
  for (const LmaFrame& f : frames) out.push_back(RecordChecked(options_, frames, f.t_s));
  return out;
}

}  // namespace bcm::perception
