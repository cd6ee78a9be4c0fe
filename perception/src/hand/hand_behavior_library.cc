#include "bcm/perception/hand/hand_behavior_library.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "bcm/core/error.h"
#include "bcm/core/line_reader.h"
#include "bcm/core/option_check.h"

namespace bcm::perception {
namespace {

constexpr int kFormatVersion = 2;
constexpr const char* kMagic = "bcm_hand_behavior_library";

bool IsValidName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

std::vector<double> Present(const std::array<double, kNumLmaFeatures>& g, std::uint32_t mask) {
  std::vector<double> out;
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (mask & (1u << f)) out.push_back(g[f]);
  }
  return out;
}

// Reads the non-comment lines of a library file.
class Reader {
 public:
  explicit Reader(const std::string& path) : reader_(path) {}

  // The next non-blank, non-comment line's tokens; ParseError at the end.
  std::vector<std::string> Next(const std::string& expecting) {
    std::string line;
    while (reader_.Next(&line)) {
      const auto tokens = SplitWhitespace(line);
      if (tokens.empty() || tokens[0].front() == '#') continue;
      return std::vector<std::string>(tokens.begin(), tokens.end());
    }
    throw ParseError(reader_.path(),
                     reader_.line_number(),
                     expecting,
                     "unexpected end of file, expecting '" + expecting + "'");
  }
  bool AtEnd() {
    std::string line;
    while (reader_.Next(&line)) {
      const auto tokens = SplitWhitespace(line);
      if (tokens.empty() || tokens[0].front() == '#') continue;
      return false;
    }
    return true;
  }
  // Tokens must be "key v1 .. v_{n}" with n = count (count < 0: any).
  std::vector<std::string> Key(const std::string& key, int count) {
    auto t = Next(key);
    if (t[0] != key) Fail(key, "expected '" + key + "', found '" + t[0] + "'");
    if (count >= 0 && static_cast<int>(t.size()) != count + 1) {
      Fail(key,
           "expected " + std::to_string(count) + " value(s) after '" + key + "', found " +
               std::to_string(t.size() - 1));
    }
    return t;
  }
  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    throw ParseError(reader_.path(), reader_.line_number(), field, message);
  }
  SourceLocation Where(const std::string& field) const { return reader_.Where(field); }
  std::size_t line() const { return reader_.line_number(); }

 private:
  LineReader reader_;
};

// The stages of HandBehaviorLibrary::Load, in file order; each fails with
// the path and line of the offending line.

// The magic line; returns the format version.
long long ReadHeader(Reader* in) {
  auto t = in->Next(kMagic);
  if (t[0] != kMagic) {
    in->Fail("magic",
             "not a hand behavior library: expected '" + std::string(kMagic) + "', found '" + t[0] +
                 "'");
  }
  if (t.size() != 2) in->Fail("version", "expected one version number");
  const long long version = ParseInt(t[1], in->Where("version"));
  if (version != 1 && version != kFormatVersion) {
    in->Fail("version",
             "unsupported version " + t[1] + " (this build reads versions 1 and " +
                 std::to_string(kFormatVersion) + ")");
  }
  return version;
}

// The option lines (adaptive_scale_multiplier from version 2 on), each
// value range-checked where the file could hold any integer.
HandBehaviorLibrary::Options ReadOptions(Reader* in, long long version) {
  HandBehaviorLibrary::Options options;
  {
    auto t = in->Key("num_samples", 1);
    const long long n = ParseInt(t[1], in->Where("num_samples"));
    if (n < 2 || n > 1000) in->Fail("num_samples", "num_samples " + t[1] + " must be in [2, 1000]");
    options.num_samples = static_cast<int>(n);
  }
  options.similarity.slope =
      ParseDouble(in->Key("similarity_slope", 1)[1], in->Where("similarity_slope"));
  options.similarity.offset =
      ParseDouble(in->Key("similarity_offset", 1)[1], in->Where("similarity_offset"));
  {
    auto t = in->Key("integral", 1);
    try {
      options.integral = FuzzyIntegralFromString(t[1]);
    } catch (const InputError& e) {
      in->Fail("integral", e.what());
    }
  }
  options.same_threshold =
      ParseDouble(in->Key("same_threshold", 1)[1], in->Where("same_threshold"));
  {
    auto t = in->Key("best_recordings", 1);
    const long long k = ParseInt(t[1], in->Where("best_recordings"));
    if (k < 1 || k > 1000000) {
      in->Fail("best_recordings", "best_recordings " + t[1] + " must be in [1, 1000000]");
    }
    options.best_recordings = static_cast<int>(k);
  }
  if (version >= 2) {
    options.adaptive_scale_multiplier = ParseDouble(in->Key("adaptive_scale_multiplier", 1)[1],
                                                    in->Where("adaptive_scale_multiplier"));
  }
  return options;
}

// Tokens 1 .. kNumLmaFeatures of a line, one value per LMA feature.
std::array<double, kNumLmaFeatures> ParseFeatureValues(Reader* in,
                                                       const std::vector<std::string>& t,
                                                       const std::string& field) {
  std::array<double, kNumLmaFeatures> values{};
  for (int f = 0; f < kNumLmaFeatures; ++f) values[f] = ParseDouble(t[f + 1], in->Where(field));
  return values;
}

// The densities line ('none' leaves them unset) and the feature_scales line.
void ReadDensitiesAndScales(Reader* in, HandBehaviorLibrary* library) {
  {
    auto t = in->Key("densities", -1);
    if (!(t.size() == 2 && t[1] == "none")) {
      if (t.size() != kNumLmaFeatures + 1) {
        in->Fail("densities",
                 "expected " + std::to_string(kNumLmaFeatures) + " densities or 'none', found " +
                     std::to_string(t.size() - 1));
      }
      const std::array<double, kNumLmaFeatures> g = ParseFeatureValues(in, t, "densities");
      try {
        library->SetDensities(g);
      } catch (const InputError& e) {
        in->Fail("densities", e.what());
      }
    }
  }
  auto t = in->Key("feature_scales", kNumLmaFeatures);
  const FeatureScales scales = ParseFeatureValues(in, t, "feature_scales");
  try {
    library->SetFeatureScales(scales);
  } catch (const InputError& e) {
    in->Fail("feature_scales", e.what());
  }
}

// One "recording" line and its feature lines, added to the library.
void ReadRecording(Reader* in, int num_samples, HandBehaviorLibrary* library) {
  auto t = in->Key("recording", 2);
  const std::string behavior = t[1];
  if (!IsValidName(behavior)) {
    in->Fail("behavior", "behavior name '" + behavior + "' must be made of [a-z0-9_]");
  }
  LmaInterval interval;
  interval.t_end_s = ParseDouble(t[2], in->Where("t_end_s"));
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    const std::string name(ToString(static_cast<LmaFeature>(f)));
    auto v = in->Key(name, -1);
    if (v.size() == 2 && v[1] == "missing") continue;
    if (static_cast<int>(v.size()) != num_samples + 1) {
      in->Fail(name,
               "expected " + std::to_string(num_samples) + " values or 'missing', found " +
                   std::to_string(v.size() - 1));
    }
    Eigen::VectorXd x(num_samples);
    for (int k = 0; k < num_samples; ++k) x[k] = ParseDouble(v[k + 1], in->Where(name));
    interval.values[f] = std::move(x);
  }
  try {
    library->AddRecording(behavior, interval);
  } catch (const InputError& e) {
    in->Fail("recording", e.what());
  }
}

}  // namespace

bool HandBehaviorLibrary::Options::IsValid(std::string* why) const {
  OptionCheck check(why, {"", " = "});
  check.AtLeast("num_samples", num_samples, 2);
  check.Nested(similarity, "similarity.");
  check.AtLeast("best_recordings", best_recordings, 1);
  check.NonNegative("adaptive_scale_multiplier", adaptive_scale_multiplier);
  check.Rule(!(adaptive_scale_multiplier > 0.0) || similarity.offset > 0.0,
             "adaptive_scale_multiplier",
             adaptive_scale_multiplier,
             "needs similarity.offset > 0 (it is " + FormatNumber(similarity.offset) + ")");
  check.InRange("same_threshold", same_threshold, 0.0, 1.0, "[0, 1]");
  check.Rule(integral == FuzzyIntegral::kSugeno || integral == FuzzyIntegral::kChoquet,
             "integral",
             static_cast<int>(integral),
             "is not a FuzzyIntegral");
  return check.ok();
}

HandBehaviorLibrary::HandBehaviorLibrary() : HandBehaviorLibrary(Options{}) {}

HandBehaviorLibrary::HandBehaviorLibrary(const Options& options)
    : options_(options), similarity_([&options] {
        ThrowIfInvalid<std::invalid_argument>(options, "HandBehaviorLibrary::Options: ");
        return options.similarity;
      }()) {}

void HandBehaviorLibrary::SetDensities(const std::array<double, kNumLmaFeatures>& densities) {
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (!std::isfinite(densities[f]) || densities[f] < 0.0 || densities[f] > 1.0) {
      std::ostringstream out;
      out << "HandBehaviorLibrary::SetDensities: density of "
          << ToString(static_cast<LmaFeature>(f)) << " = " << densities[f]
          << " must be finite and in [0, 1]";
      throw InputError(out.str());
    }
  }
  std::vector<double> all(densities.begin(), densities.end());
  if (!HasLambdaMeasure(all)) {
    throw InputError(
        "HandBehaviorLibrary::SetDensities: no lambda measure exists over these densities (all "
        "zero, or a single nonzero one below 1)");
  }
  densities_ = densities;
  has_densities_ = true;
}

void HandBehaviorLibrary::SetFeatureScales(const FeatureScales& scales) {
  ValidateFeatureScales(scales, "HandBehaviorLibrary::SetFeatureScales");
  scales_ = scales;
}

void HandBehaviorLibrary::ValidateInterval(const LmaInterval& interval,
                                           const std::string& where) const {
  int present = 0;
  for (int f = 0; f < kNumLmaFeatures; ++f) {
    if (!interval.values[f]) continue;
    ++present;
    const Eigen::VectorXd& v = *interval.values[f];
    if (v.size() != options_.num_samples || !v.allFinite()) {
      std::ostringstream out;
      out << where << ": feature " << ToString(static_cast<LmaFeature>(f)) << " has " << v.size()
          << " samples" << (v.allFinite() ? "" : " with a non-finite value") << " (need "
          << options_.num_samples << " finite values)";
      throw InputError(out.str());
    }
  }
  if (present == 0) throw InputError(where + ": the interval has no feature");
}

void HandBehaviorLibrary::AddRecording(const std::string& behavior, const LmaInterval& interval) {
  if (!IsValidName(behavior)) {
    throw InputError("HandBehaviorLibrary::AddRecording: behavior name '" + behavior +
                     "' must be non-empty and made of [a-z0-9_]");
  }
  ValidateInterval(interval, "HandBehaviorLibrary::AddRecording('" + behavior + "')");
  recordings_.push_back(Recording{behavior, interval});
}

std::vector<std::string> HandBehaviorLibrary::behaviors() const {
  std::vector<std::string> out;
  for (const auto& r : recordings_) out.push_back(r.behavior);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::size_t HandBehaviorLibrary::num_recordings(const std::string& behavior) const {
  return static_cast<std::size_t>(
      std::count_if(recordings_.begin(), recordings_.end(), [&behavior](const Recording& r) {
        return r.behavior == behavior;
      }));
}

HandBehaviorLibrary::Match HandBehaviorLibrary::Identify(const LmaInterval& observed) const {
  if (recordings_.empty()) throw InputError("HandBehaviorLibrary::Identify: the library is empty");
  if (!has_densities_) {
    throw InputError("HandBehaviorLibrary::Identify: densities not set (call SetDensities)");
  }
  ValidateInterval(observed, "HandBehaviorLibrary::Identify");

  // One measure per set of common features (usually all 22): lambda is
  // solved once per distinct set, not once per recording.
  std::vector<std::pair<std::uint32_t, std::optional<LambdaFuzzyMeasure>>> cache;
  Match match;
  for (const auto& name : behaviors()) match.scores[name] = std::nullopt;
  std::vector<double> h;
  h.reserve(kNumLmaFeatures);
  // Fused similarities per behavior, indexed like `names` (one map lookup
  // per distinct behavior, not per recording).
  const std::vector<std::string> names = behaviors();
  std::vector<std::vector<double>> fused_by_behavior(names.size());
  std::size_t last = 0;
  // Distances (12) to every recording first: the adaptive scales need them all.
  std::vector<FeatureDistances> distances(recordings_.size());
  for (std::size_t i = 0; i < recordings_.size(); ++i) {
    distances[i] = HandSimilarity::Distances(observed, recordings_[i].interval);
  }
  match.feature_scales = scales_;
  if (options_.adaptive_scale_multiplier > 0.0) {
    std::vector<double> column;
    column.reserve(recordings_.size());
    for (int f = 0; f < kNumLmaFeatures; ++f) {
      column.clear();
      for (const FeatureDistances& d : distances) {
        if (d[f]) column.push_back(*d[f]);
      }
      if (column.empty()) continue;
      // The lower median for an even count (a value that occurs).
      const std::size_t k = (column.size() - 1) / 2;
      std::nth_element(
          column.begin(), column.begin() + static_cast<std::ptrdiff_t>(k), column.end());
      if (column[k] > 0.0) {
        match.feature_scales[f] =
            options_.adaptive_scale_multiplier * column[k] / options_.similarity.offset;
      }
    }
  }
  for (std::size_t i = 0; i < recordings_.size(); ++i) {
    const Recording& r = recordings_[i];
    std::uint32_t mask = 0;
    h.clear();
    for (int f = 0; f < kNumLmaFeatures; ++f) {
      if (distances[i][f]) {
        mask |= 1u << f;
        h.push_back(similarity_.FromDistance(*distances[i][f] / match.feature_scales[f]));
      }
    }
    auto it =
        std::find_if(cache.begin(), cache.end(), [mask](const auto& c) { return c.first == mask; });
    if (it == cache.end()) {
      const std::vector<double> g = Present(densities_, mask);
      std::optional<LambdaFuzzyMeasure> m;
      if (!g.empty() && HasLambdaMeasure(g)) m.emplace(g);
      cache.emplace_back(mask, std::move(m));
      it = cache.end() - 1;
    }
    if (!it->second) {
      ++match.not_comparable;
      continue;
    }
    ++match.compared;
    const double fused = it->second->Integrate(h, options_.integral);
    if (names[last] != r.behavior) {
      last = static_cast<std::size_t>(std::lower_bound(names.begin(), names.end(), r.behavior) -
                                      names.begin());
    }
    fused_by_behavior[last].push_back(fused);
  }
  // A behavior's score: the mean of its best_recordings largest fused
  // similarities (fewer if it has fewer comparable recordings).
  for (std::size_t b = 0; b < names.size(); ++b) {
    const std::string& name = names[b];
    std::vector<double>& values = fused_by_behavior[b];
    if (values.empty()) continue;
    const std::size_t k = std::min<std::size_t>(options_.best_recordings, values.size());
    std::partial_sort(values.begin(), values.begin() + k, values.end(), std::greater<double>());
    double sum = 0.0;
    for (std::size_t i = 0; i < k; ++i) sum += values[i];
    match.scores[name] = sum / k;
  }
  for (const auto& [name, score] : match.scores) {
    if (score && (!match.computable || *score > match.score)) {
      match.computable = true;
      match.behavior = name;
      match.score = *score;
    }
  }
  match.same = match.computable && match.score >= options_.same_threshold;
  return match;
}

std::string HandBehaviorLibrary::ToText() const {
  std::ostringstream out;
  out.precision(17);
  out << "# bcm hand behavior library: LMA intervals per learnt behavior\n";
  out << kMagic << " " << kFormatVersion << "\n";
  out << "num_samples " << options_.num_samples << "\n";
  out << "similarity_slope " << options_.similarity.slope << "\n";
  out << "similarity_offset " << options_.similarity.offset << "\n";
  out << "integral " << ToString(options_.integral) << "\n";
  out << "same_threshold " << options_.same_threshold << "\n";
  out << "best_recordings " << options_.best_recordings << "\n";
  out << "adaptive_scale_multiplier " << options_.adaptive_scale_multiplier << "\n";
  out << "densities";
  if (has_densities_) {
    for (double g : densities_) out << " " << g;
  } else {
    out << " none";
  }
  out << "\n";
  out << "feature_scales";
  for (double x : scales_) out << " " << x;
  out << "\n";
  out << "recordings " << recordings_.size() << "\n";
  for (const Recording& r : recordings_) {
    out << "recording " << r.behavior << " " << r.interval.t_end_s << "\n";
    for (int f = 0; f < kNumLmaFeatures; ++f) {
      out << ToString(static_cast<LmaFeature>(f));
      if (r.interval.values[f]) {
        for (double v : *r.interval.values[f]) out << " " << v;
      } else {
        out << " missing";
      }
      out << "\n";
    }
  }
  out << "end\n";
  return out.str();
}

void HandBehaviorLibrary::Save(const std::string& path) const {
  WriteFileAtomically(path, ToText());
}

HandBehaviorLibrary HandBehaviorLibrary::Load(const std::string& path) {
  RequireRegularFile(path, "hand behavior library");
  Reader in(path);
  const long long version = ReadHeader(&in);
  const Options options = ReadOptions(&in, version);
  std::string why;
  if (!options.IsValid(&why)) in.Fail("options", "invalid options: " + why);
  HandBehaviorLibrary library(options);
  ReadDensitiesAndScales(&in, &library);
  long long count = 0;
  {
    auto t = in.Key("recordings", 1);
    count = ParseInt(t[1], in.Where("recordings"));
    if (count < 0) in.Fail("recordings", "recordings " + t[1] + " must be >= 0");
  }
  for (long long i = 0; i < count; ++i) ReadRecording(&in, options.num_samples, &library);
  in.Key("end", 0);
  if (!in.AtEnd()) in.Fail("end", "content after 'end'");
  return library;
}

}  // namespace bcm::perception
