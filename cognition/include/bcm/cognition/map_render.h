// PNG figures of the cognitive map (as paper Fig. 13b): one heat map per
// body behavior layer and one of the total person evidence (counts per
// cell: decayed seconds of evidence, printed in the cells that hold at
// least one), with a color bar and grid coordinates in metres; and one
// normality map per behavior (the Judge score of a person doing that
// behavior at the cell centre). Never-seen cells are light grey; cells seen
// with nobody there are the bottom of the color scale, so "never seen"
// and "seen, nobody does this here" differ on the figure too. An occupancy
// map (SetBackground) adds the walls and objects in dark grey.
//
// Pipeline: CognitiveMap (cognitive_map.h) -> here -> bcm::Image -> PNG
// (bcm map render, reports, debugging).
//
//   bcm::cognition::MapRenderer renderer;
//   bcm::Image sit = renderer.RenderLayer(map, bcm::perception::BodyBehavior::kSit);
//   auto written = renderer.WriteAll(map, "out/");  // stand.png ... normality_sit.png
#ifndef BCM_COGNITION_MAP_RENDER_H_
#define BCM_COGNITION_MAP_RENDER_H_

#include <optional>
#include <string>
#include <vector>

#include "bcm/cognition/cognitive_map.h"
#include "bcm/core/image.h"

namespace bcm::cognition {

// An occupancy map drawn under the heat maps (as the ROS map_server files
// `bcm slam` writes): its occupied cells are drawn dark over the layers, so
// the walls and objects show where the behaviors happen.
struct OccupancyBackground {
  double origin_x_m = 0.0;  // map frame position of cell (0, 0)'s lower-left corner
  double origin_y_m = 0.0;
  double resolution_m = 0.05;  // > 0
  int width = 0;               // cells along x
  int height = 0;              // cells along y
  // Row-major from the lowest y row (the map frame, not the image's rows):
  // true = occupied.
  std::vector<bool> occupied;
  // InputError unless sizes match and the resolution is finite and > 0.
  void Validate() const;
};

class MapRenderer {
 public:
  struct Options {
    int cell_px = 20;             // pixels per cell side; in [4, 100]
    bool print_counts = true;     // counts in the cells (when cell_px >= 18)
    double tick_spacing_m = 1.0;  // grid coordinate ticks; > 0
    bool IsValid(std::string* why) const;
  };

  MapRenderer();
  // Throws std::invalid_argument on invalid options.
  explicit MapRenderer(const Options& options);

  // The heat map of one layer (nullopt = the total over the layers).
  Image RenderLayer(const CognitiveMap& map, std::optional<perception::BodyBehavior> layer) const;
  // The normality score of a person doing `behavior` at each cell centre.
  Image RenderNormality(const CognitiveMap& map, perception::BodyBehavior behavior) const;
  // Writes stand.png, sit.png, pick_up.png, total.png and normality_<b>.png
  // into `directory` (which must exist: InputError otherwise); returns the
  // paths. IoError if a file cannot be written.
  std::vector<std::string> WriteAll(const CognitiveMap& map, const std::string& directory) const;

  // Draws `background`'s occupied cells on every later image (Validate()d:
  // InputError). Without one, the layers alone are drawn.
  void SetBackground(const OccupancyBackground& background);

  // Pixel of the top-left corner of a cell in the rendered images.
  Eigen::Vector2i CellCorner(const CognitiveMap& map, const CellIndex& cell) const;

  static constexpr Rgb kNeverSeen{215, 215, 215};

 private:
  Image Frame(const CognitiveMap& map, const std::string& title) const;
  void ColorBar(Image& image,
                const CognitiveMap& map,
                double max_value,
                const std::string& unit) const;

  void DrawBackground(Image& image, const CognitiveMap& map) const;

  Options options_;
  std::optional<OccupancyBackground> background_;
};

}  // namespace bcm::cognition

#endif  // BCM_COGNITION_MAP_RENDER_H_
