#include "bcm/evaluation/slam/slam_evaluation.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "bcm/core/error.h"

namespace bcm::evaluation {

std::string RelationsScore::BriefReport() const {
  std::ostringstream out;
  out << n << " relations: trans " << std::fixed << std::setprecision(4) << trans_mean_m << " +- "
      << trans_std_m << " m, rot " << std::setprecision(3) << rot_mean_deg << " +- " << rot_std_deg
      << " deg";
  return out.str();
}

namespace {

void MeanStd(const std::vector<double>& v, double* mean, double* std_dev) {
  double sum = 0.0;
  for (double x : v) sum += x;
  *mean = sum / v.size();
  double ss = 0.0;
  for (double x : v) ss += (x - *mean) * (x - *mean);
  *std_dev = std::sqrt(ss / v.size());
}

}  // namespace

RelationsScore ScoreRelations(const std::vector<Relation>& relations,
                              const std::vector<RelationMatch>& matches,
                              const std::vector<estimation::Pose2>& T_world_scan) {
  for (std::size_t k = 0; k < matches.size(); ++k) {
    const RelationMatch& m = matches[k];
    std::ostringstream out;
    if (m.relation >= relations.size()) {
      out << "ScoreRelations: match " << k << " names relation " << m.relation << " but there are "
          << relations.size();
    } else if (m.scan1 >= T_world_scan.size() || m.scan2 >= T_world_scan.size()) {
      out << "ScoreRelations: match " << k << " names scans " << m.scan1 << " and " << m.scan2
          << " but the trajectory has " << T_world_scan.size() << " poses";
    } else if (!T_world_scan[m.scan1].IsFinite() || !T_world_scan[m.scan2].IsFinite()) {
      out << "ScoreRelations: match " << k << ": pose " << m.scan1 << " or " << m.scan2
          << " is not finite";
    } else {
      continue;
    }
    throw InputError(out.str());
  }
  RelationsScore score;
  score.n = matches.size();
  if (matches.empty()) return score;
  for (const RelationMatch& m : matches) {
    const estimation::Pose2 estimate = T_world_scan[m.scan1].between(T_world_scan[m.scan2]);
    const estimation::Pose2 error = relations[m.relation].T_1_2.between(estimate);
    score.trans_error_m.push_back(error.translation().norm());
    score.rot_error_deg.push_back(std::abs(error.theta()) * 180.0 / M_PI);
  }
  MeanStd(score.trans_error_m, &score.trans_mean_m, &score.trans_std_m);
  MeanStd(score.rot_error_deg, &score.rot_mean_deg, &score.rot_std_deg);
  return score;
}

SampledRelations SampleRelations(const std::vector<double>& t_s,
                                 const std::vector<estimation::Pose2>& T_world_reference,
                                 const std::vector<double>& distances_m) {
  if (t_s.size() != T_world_reference.size()) {
    throw InputError("SampleRelations: " + std::to_string(t_s.size()) + " times but " +
                     std::to_string(T_world_reference.size()) + " reference poses");
  }
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (!std::isfinite(t_s[i]) || !T_world_reference[i].IsFinite()) {
      throw InputError("SampleRelations: reference pose " + std::to_string(i) + " is not finite");
    }
  }
  for (double d : distances_m) {
    if (!(d > 0.0) || !std::isfinite(d)) {
      throw InputError("SampleRelations: distance " + std::to_string(d) +
                       " m must be finite and > 0");
    }
  }
  const std::size_t n = t_s.size();
  std::vector<double> path_m(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    path_m[i] =
        path_m[i - 1] +
        (T_world_reference[i].translation() - T_world_reference[i - 1].translation()).norm();
  }
  SampledRelations out;
  for (double d : distances_m) {
    std::size_t count = 0;
    std::size_t j = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (j <= i) j = i + 1;
      while (j < n && path_m[j] - path_m[i] < d) ++j;
      if (j >= n) break;
      Relation r;
      r.t1_s = t_s[i];
      r.t2_s = t_s[j];
      r.T_1_2 = T_world_reference[i].between(T_world_reference[j]);
      RelationMatch m;
      m.relation = out.relations.size();
      m.scan1 = i;
      m.scan2 = j;
      out.relations.push_back(r);
      out.matches.push_back(m);
      ++count;
    }
    out.per_distance.push_back(count);
  }
  return out;
}

}  // namespace bcm::evaluation
