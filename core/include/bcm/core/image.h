// A small RGB raster with the drawing the project's figures need (maps,
// heat maps, the simulated world, skeletons), written as PNG through libpng.
// OpenCV stays private to perception; every other module draws with this.
//
//   bcm::Image image(400, 300, bcm::Rgb{255, 255, 255});
//   image.DrawLine({10, 10}, {200, 150}, bcm::Rgb{0, 0, 0}, 2.0);
//   image.DrawText({12, 280}, "intel 910 scans", bcm::Rgb{0, 0, 0}, 2);
//   bcm::WritePng(image, "out.png");
#ifndef BCM_CORE_IMAGE_H_
#define BCM_CORE_IMAGE_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace bcm {

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

// Color of `value` in [0, 1] on a perceptually ordered map (viridis-like);
// values outside are an InputError (callers normalise explicitly).
Rgb ColorMap(double value);

// Pixel coordinates: x to the right, y down, (0, 0) the top-left pixel's
// centre. Drawing outside the image is clipped, never an error.
class Image {
 public:
  Image() = default;
  // Throws InputError unless 0 < width, height <= 32768.
  Image(int width, int height, Rgb fill = Rgb{255, 255, 255});

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return width_ == 0; }

  // Throws InputError outside the image.
  Rgb At(int x, int y) const;
  void Set(int x, int y, Rgb color);  // clipped
  // Alpha-blends `color` over the pixel (alpha in [0, 1]); clipped.
  void Blend(int x, int y, Rgb color, double alpha);

  void Fill(Rgb color);
  void FillRect(int x0, int y0, int x1, int y1, Rgb color);  // inclusive corners
  void DrawRect(int x0, int y0, int x1, int y1, Rgb color, int thickness = 1);
  void DrawLine(const Eigen::Vector2d& a,
                const Eigen::Vector2d& b,
                Rgb color,
                double thickness_px = 1.0);
  void DrawPolyline(const std::vector<Eigen::Vector2d>& points,
                    Rgb color,
                    double thickness_px = 1.0,
                    bool closed = false);
  void FillPolygon(const std::vector<Eigen::Vector2d>& points, Rgb color);
  void FillCircle(const Eigen::Vector2d& center, double radius_px, Rgb color);
  void DrawCircle(const Eigen::Vector2d& center,
                  double radius_px,
                  Rgb color,
                  double thickness_px = 1.0);
  // Text in a built-in 5x7 pixel font (printable ASCII; other characters are
  // drawn as '?'), each font pixel `scale` x `scale` image pixels; `top_left`
  // is the corner of the first character cell (6 x 8 font pixels per cell).
  void DrawText(const Eigen::Vector2d& top_left, std::string_view text, Rgb color, int scale = 1);
  static int TextWidth(std::string_view text, int scale = 1) {
    return static_cast<int>(text.size()) * 6 * scale;
  }

  // Row-major RGB bytes, 3 per pixel.
  const std::vector<std::uint8_t>& data() const { return data_; }

  bool operator==(const Image& o) const {
    return width_ == o.width_ && height_ == o.height_ && data_ == o.data_;
  }
  bool operator!=(const Image& o) const { return !(*this == o); }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> data_;
};

// Writes `image` as an 8-bit RGB PNG, atomically (temporary file + rename).
// Throws InputError for an empty image, IoError if the file cannot be written.
void WritePng(const Image& image, const std::string& path);
// Reads a PNG (for tests and map loading) as 8-bit RGB: RGB and grey of any
// depth, palette images; 16-bit samples are reduced to 8 bits, an alpha
// channel is dropped (not composited). Throws InputError naming the path if
// it is missing or a directory, ParseError (an InputError, line 0) if it is
// not a PNG or is corrupt or truncated, IoError if it cannot be read.
Image ReadPng(const std::string& path);

}  // namespace bcm

#endif  // BCM_CORE_IMAGE_H_
