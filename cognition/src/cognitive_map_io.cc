// Persistence of the cognitive map: a versioned binary format with a CRC32
// of the payload, written atomically (see cognitive_map.h for the layout).
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"

namespace bcm::cognition {
namespace {

constexpr char kMagic[8] = {'B', 'C', 'M', 'C', 'M', 'A', 'P', '1'};
constexpr std::uint32_t kVersion = 2;  // 2: visit bins, smoothing and visit options
constexpr std::size_t kHeaderSize = 8 + 4 + 8;

class Writer {
 public:
  void U8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) U8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) U8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void I32(int v) { U32(static_cast<std::uint32_t>(v)); }
  void F64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    U64(bits);
  }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::string_view bytes, std::string path) : bytes_(bytes), path_(std::move(path)) {}
  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    throw ParseError(path_, 0, field, message + " (at byte " + std::to_string(pos_) + ")");
  }
  void Need(std::size_t n, const std::string& field) const {
    if (bytes_.size() - pos_ < n) Fail(field, "payload ends early: truncated or corrupt map");
  }
  std::uint8_t U8(const std::string& field) {
    Need(1, field);
    return static_cast<std::uint8_t>(bytes_[pos_++]);
  }
  std::uint32_t U32(const std::string& field) {
    Need(4, field);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(std::uint8_t(bytes_[pos_++])) << (8 * i);
    return v;
  }
  std::uint64_t U64(const std::string& field) {
    Need(8, field);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= std::uint64_t(std::uint8_t(bytes_[pos_++])) << (8 * i);
    return v;
  }
  int I32(const std::string& field) { return static_cast<int>(U32(field)); }
  double F64(const std::string& field) {
    const std::uint64_t bits = U64(field);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isnan(v)) Fail(field, "is NaN");
    return v;
  }
  double Finite(const std::string& field) {
    const double v = F64(field);
    if (!std::isfinite(v)) Fail(field, "is not finite");
    return v;
  }
  double NonNegative(const std::string& field) {
    const double v = Finite(field);
    if (v < 0) Fail(field, "is negative");
    return v;
  }
  bool done() const { return pos_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::string path_;
  std::size_t pos_ = 0;
};

std::uint32_t Crc(std::string_view payload) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::size_t pos = 0;
  while (pos < payload.size()) {
    const std::size_t n = std::min<std::size_t>(payload.size() - pos, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(payload.data() + pos), static_cast<uInt>(n));
    pos += n;
  }
  return static_cast<std::uint32_t>(crc);
}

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
  const std::string payload = CognitiveMapCodec::Payload(*this);
  Writer w;
  for (char c : kMagic) w.U8(static_cast<std::uint8_t>(c));
  w.U32(kVersion);
  w.U64(payload.size());
  std::string out = std::move(w.str());
  out += payload;
  Writer crc;
  crc.U32(Crc(payload));
  out += crc.str();
  return out;
}

void CognitiveMap::Save(const std::string& path) const { WriteFileAtomically(path, Serialize()); }

CognitiveMap CognitiveMap::Deserialize(std::string_view bytes, const std::string& path) {
  if (bytes.size() < kHeaderSize || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    throw ParseError(path,
                     0,
                     "magic",
                     "not a bcm cognitive map (expected the \"BCMCMAP1\" header, file has " +
                         std::to_string(bytes.size()) + " bytes)");
  }
  Reader header(bytes.substr(8, 12), path);
  const std::uint32_t version = header.U32("version");
  if (version != kVersion) {
    throw ParseError(path,
                     0,
                     "version",
                     "map file version " + std::to_string(version) + ", this build reads version " +
                         std::to_string(kVersion) + " only");
  }
  const std::uint64_t size = header.U64("payload_size");
  const std::uint64_t available = bytes.size() - kHeaderSize;
  if (available < 4 || size != available - 4) {
    throw ParseError(path,
                     0,
                     "payload_size",
                     "header announces a " + std::to_string(size) +
                         "-byte payload plus checksum, "
                         "file holds " +
                         std::to_string(available) +
                         " bytes after the header: "
                         "truncated or corrupt map");
  }
  const std::string_view payload = bytes.substr(kHeaderSize, size);
  Reader tail(bytes.substr(kHeaderSize + size), path);
  const std::uint32_t stored = tail.U32("crc32");
  const std::uint32_t actual = Crc(payload);
  if (stored != actual) {
    std::ostringstream os;
    os << std::hex << "checksum mismatch (stored crc32 0x" << stored << ", content 0x" << actual
       << "): corrupt map";
    throw ParseError(path, 0, "crc32", os.str());
  }
  Reader reader(payload, path);
  return CognitiveMapCodec::FromPayload(reader);
}

CognitiveMap CognitiveMap::Load(const std::string& path) {
  RequireRegularFile(path, "cognitive map");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open cognitive map '" + path + "' for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw IoError("cannot read cognitive map '" + path + "'");
  return Deserialize(buffer.str(), path);
}

}  // namespace bcm::cognition
