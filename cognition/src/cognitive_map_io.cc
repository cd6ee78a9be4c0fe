// Persistence of the cognitive map: a versioned binary format with a CRC32
// of the payload, written atomically (see cognitive_map.h for the layout).
#include <cmath>
#include <limits>
#include <string>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/core/binary_io.h"
#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"

namespace bcm::cognition {
namespace {

using binary_io::Reader;
using binary_io::Writer;

constexpr binary_io::Envelope kEnvelope{
    "BCMCMAP1", 2, "cognitive map"};  // version 2: visit bins, smoothing and visit options

}  // namespace

class CognitiveMapCodec {
 public:
  static void WriteOptions(const CognitiveMap::Options& o, Writer& w) {
    for (double v :
         {o.origin_x_m, o.origin_y_m, o.width_m, o.height_m, o.cell_size_m, o.truncation_sigma}) {
      w.F64(v);
    }
    w.I32(o.max_cells_per_interval);
    for (double v : {o.pedestrian_speed_mps,
                     o.probability_tolerance,
                     o.dirichlet_prior,
                     o.occupancy_prior,
                     o.credible_level,
                     o.half_life_s,
                     o.recent_half_life_s}) {
      w.F64(v);
    }
    w.I32(o.change_radius_cells);
    w.F64(o.change_min_recent_s);
    w.F64(o.change_contradiction);
    w.F64(o.change_window_s);
    w.I32(o.change_min_visits);
    w.F64(o.change_visit_gap_s);
    w.I32(o.max_prototypes);
    w.I32(o.num_samples);
    w.F64(o.prototype_merge_similarity);
    w.F64(o.prototype_min_probability);
    for (double g : o.hand_densities) w.F64(g);
    w.F64(o.similarity.slope);
    w.F64(o.similarity.offset);
    w.F64(o.frequency_threshold);
    w.F64(o.occupancy_threshold);
    w.F64(o.occupancy_smoothing_m);
    w.I32(o.hand_search_radius_cells);
    w.F64(o.normality_threshold);
  }

  static CognitiveMap::Options ReadOptions(Reader& r) {
    CognitiveMap::Options o;
    o.origin_x_m = r.F64("origin_x_m");
    o.origin_y_m = r.F64("origin_y_m");
    o.width_m = r.F64("width_m");
    o.height_m = r.F64("height_m");
    o.cell_size_m = r.F64("cell_size_m");
    o.truncation_sigma = r.F64("truncation_sigma");
    o.max_cells_per_interval = r.I32("max_cells_per_interval");
    o.pedestrian_speed_mps = r.F64("pedestrian_speed_mps");
    o.probability_tolerance = r.F64("probability_tolerance");
    o.dirichlet_prior = r.F64("dirichlet_prior");
    o.occupancy_prior = r.F64("occupancy_prior");
    o.credible_level = r.F64("credible_level");
    o.half_life_s = r.F64("half_life_s");
    o.recent_half_life_s = r.F64("recent_half_life_s");
    o.change_radius_cells = r.I32("change_radius_cells");
    o.change_min_recent_s = r.F64("change_min_recent_s");
    o.change_contradiction = r.F64("change_contradiction");
    o.change_window_s = r.F64("change_window_s");
    o.change_min_visits = r.I32("change_min_visits");
    o.change_visit_gap_s = r.F64("change_visit_gap_s");
    o.max_prototypes = r.I32("max_prototypes");
    o.num_samples = r.I32("num_samples");
    o.prototype_merge_similarity = r.F64("prototype_merge_similarity");
    o.prototype_min_probability = r.F64("prototype_min_probability");
    for (double& g : o.hand_densities) g = r.F64("hand_densities");
    o.similarity.slope = r.F64("similarity_slope");
    o.similarity.offset = r.F64("similarity_offset");
    o.frequency_threshold = r.F64("frequency_threshold");
    o.occupancy_threshold = r.F64("occupancy_threshold");
    o.occupancy_smoothing_m = r.F64("occupancy_smoothing_m");
    o.hand_search_radius_cells = r.I32("hand_search_radius_cells");
    o.normality_threshold = r.F64("normality_threshold");
    std::string why;
    if (!o.IsValid(&why)) r.Fail("options", "invalid options: " + why);
    return o;
  }

  static std::string Payload(const CognitiveMap& m) {
    Writer w;
    WriteOptions(m.options_, w);
    w.I32(m.cells_x_);
    w.I32(m.cells_y_);
    w.F64(m.t_now_s_);
    w.F64(m.t_ref_long_s_);
    w.F64(m.t_ref_recent_s_);
    for (const CognitiveMap::Cell& c : m.cells_) {
      for (double v : c.mass) w.F64(v);
      w.F64(c.empty);
      for (double v : c.recent_mass) w.F64(v);
      w.F64(c.recent_empty);
      w.F64(c.first_observed_s);
      w.F64(c.last_observed_s);
      w.U64(c.observations);
      w.U64(c.visit_bins);
      w.U64(static_cast<std::uint64_t>(c.visit_bin));
    }
    w.U64(m.prototypes_.size());
    for (const auto& [index, layers] : m.prototypes_) {
      w.I32(index);
      for (const auto& layer : layers) {
        w.U32(static_cast<std::uint32_t>(layer.size()));
        for (const CognitiveMap::Prototype& p : layer) {
          w.F64(p.weight);
          w.F64(p.mean.t_end_s);
          for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
            const auto& v = p.mean.values[f];
            w.U8(v ? 1 : 0);
            w.F64(p.feature_weight[f]);
            if (v) {
              for (int s = 0; s < v->size(); ++s) w.F64((*v)[s]);
            }
          }
        }
      }
    }
    return std::move(w.str());
  }

  static CognitiveMap FromPayload(Reader& r) {
    CognitiveMap m(ReadOptions(r));
    const int cx = r.I32("cells_x"), cy = r.I32("cells_y");
    if (cx != m.cells_x_ || cy != m.cells_y_) {
      r.Fail("cells_x",
             "grid " + std::to_string(cx) + " x " + std::to_string(cy) +
                 " does not match the options' " + std::to_string(m.cells_x_) + " x " +
                 std::to_string(m.cells_y_));
    }
    m.t_now_s_ = r.F64("t_now_s");
    if (m.t_now_s_ == std::numeric_limits<double>::infinity()) r.Fail("t_now_s", "is +inf");
    m.t_ref_long_s_ = r.Finite("t_ref_long_s");
    m.t_ref_recent_s_ = r.Finite("t_ref_recent_s");
    for (CognitiveMap::Cell& c : m.cells_) {
      for (double& v : c.mass) v = r.NonNegative("cell.mass");
      c.empty = r.NonNegative("cell.empty");
      for (double& v : c.recent_mass) v = r.NonNegative("cell.recent_mass");
      c.recent_empty = r.NonNegative("cell.recent_empty");
      c.first_observed_s = r.Finite("cell.first_observed_s");
      c.last_observed_s = r.Finite("cell.last_observed_s");
      c.observations = r.U64("cell.observations");
      c.visit_bins = r.U64("cell.visit_bins");
      c.visit_bin = static_cast<std::int64_t>(r.U64("cell.visit_bin"));
    }
    const std::uint64_t num = r.U64("prototype_cells");
    if (num > m.cells_.size()) r.Fail("prototype_cells", "more than the grid's cells");
    int previous = -1;
    for (std::uint64_t k = 0; k < num; ++k) {
      const int index = r.I32("prototype_cell");
      if (index <= previous || index >= static_cast<int>(m.cells_.size())) {
        r.Fail("prototype_cell", "index " + std::to_string(index) + " out of order or range");
      }
      previous = index;
      CognitiveMap::Layers& layers = m.prototypes_[index];
      for (auto& layer : layers) {
        const std::uint32_t count = r.U32("prototype_count");
        if (count > static_cast<std::uint32_t>(m.options_.max_prototypes)) {
          r.Fail("prototype_count", std::to_string(count) + " exceeds max_prototypes");
        }
        layer.resize(count);
        for (CognitiveMap::Prototype& p : layer) {
          p.weight = r.NonNegative("prototype.weight");
          p.mean.t_end_s = r.Finite("prototype.t_end_s");
          for (int f = 0; f < perception::kNumLmaFeatures; ++f) {
            const std::uint8_t present = r.U8("prototype.present");
            if (present > 1) r.Fail("prototype.present", "flag is neither 0 nor 1");
            p.feature_weight[f] = r.NonNegative("prototype.feature_weight");
            if (present) {
              Eigen::VectorXd v(m.options_.num_samples);
              for (int s = 0; s < v.size(); ++s) v[s] = r.Finite("prototype.value");
              p.mean.values[f] = std::move(v);
            }
          }
        }
      }
    }
    if (!r.done()) r.Fail("payload", "trailing bytes after the map");
    return m;
  }
};

std::string CognitiveMap::Serialize() const {
  return binary_io::Wrap(kEnvelope, CognitiveMapCodec::Payload(*this));
}

void CognitiveMap::Save(const std::string& path) const { WriteFileAtomically(path, Serialize()); }

CognitiveMap CognitiveMap::Deserialize(std::string_view bytes, const std::string& path) {
  Reader reader(binary_io::Unwrap(bytes, path, kEnvelope), path);
  return CognitiveMapCodec::FromPayload(reader);
}

CognitiveMap CognitiveMap::Load(const std::string& path) {
  return Deserialize(binary_io::ReadFile(path, "cognitive map"), path);
}

}  // namespace bcm::cognition
