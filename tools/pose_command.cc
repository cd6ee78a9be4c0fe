// `bcm pose`: 2D human pose (COCO-18) with the pose CNN on OpenCV DNN and
// PAF decoding (perception/network.h), on one image, a folder of images or a
// video, writing OpenPose-format JSON (`<name>_keypoints.json`) and
// optionally the images with the skeletons drawn.
//
//   bcm pose --image p3.jpg --json            # OpenPose JSON on stdout
//   bcm pose --image p3.jpg --draw p3.png     # summary on stdout, drawing
//   bcm pose --images DIR --out JSON_DIR [--draw PNG_DIR]
//   bcm pose --video FILE --out JSON_DIR [--draw PNG_DIR]
//
// Without --model the network models/pose/mobilenet_v2_small_graph_opt_
// opencv_368x432.pb is looked for in $BCM_DATA_DIR, the install's
// share/bcm, $BCM_SHARED_DIR and, from the build tree, the configured shared
// folder, in that order (tools/data_path.h, docs/install.md).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "bcm/core/error.h"
#include "bcm/core/image.h"
#include "bcm/core/option_check.h"
#include "bcm/perception/pose/keypoint_layout.h"
#include "bcm/perception/pose/network.h"
#include "bcm/perception/pose/openpose_json.h"
#include "bcm/perception/pose/skeleton_drawing.h"
#include "bcm/perception/pose/video_reader.h"

#include "command.h"
#include "data_path.h"

namespace bcm::tools {
namespace {

namespace fs = std::filesystem;
using perception::PafDecoder;
using perception::PoseNetwork;
using perception::Skeleton2D;

struct PoseArgs {
  std::string model;
  std::string prototxt;
  std::string image;
  std::string images;
  std::string video;
  std::string out;
  std::string draw;
  std::string layout = "coco18";
  bool json = false;
  int threads = 0;
  int progress_every = 10;
};

std::string DefaultModelPath() {
  return FindDataFile(DataPlaces(kPoseModelFile, DataEnvFromProcess()),
                      "pose",
                      std::string("pose model (") + kPoseModelFile + ")",
                      "--model");
}

// Throws InputError unless `path` is an existing regular file.
void RequireInputFile(const std::string& path, const char* what) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError(std::string("pose: ") + what + " '" + path + "' does not exist");
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(std::string("pose: ") + what + " '" + path + "' is not a file");
  }
}

void MakeFolder(const std::string& path, const char* option) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path)) {
    throw IoError(std::string("pose: cannot create the ") + option + " folder '" + path +
                  "': " + (ec ? ec.message() : "not a directory"));
  }
}

bool IsImageName(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(
      ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* known :
       {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp", ".ppm", ".pgm"}) {
    if (ext == known) return true;
  }
  return false;
}

// The image files of `folder` (not recursive) in byte order of their names;
// `*skipped` counts the other entries.
std::vector<std::string> ListImages(const std::string& folder, int* skipped) {
  std::error_code ec;
  if (!fs::exists(folder, ec))
    throw InputError("pose: --images folder '" + folder + "' does not exist");
  if (!fs::is_directory(folder, ec)) {
    throw InputError("pose: --images '" + folder + "' is not a folder");
  }
  std::vector<std::string> paths;
  *skipped = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    if (e.is_regular_file() && IsImageName(e.path())) {
      paths.push_back(e.path().string());
    } else {
      ++*skipped;
    }
  }
  if (ec) throw IoError("pose: cannot list '" + folder + "': " + ec.message());
  if (paths.empty()) {
    throw InputError(
        "pose: --images folder '" + folder +
        "' holds no image file (.jpg, .jpeg, .png, .bmp, .tif, .tiff, .webp, .ppm, .pgm)");
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

int CountKeypoints(const std::vector<Skeleton2D>& people) {
  int n = 0;
  for (const Skeleton2D& s : people) n += s.NumPresent();
  return n;
}

// Frame-by-frame work shared by --images and --video.
class FrameSink {
 public:
  FrameSink(const PoseArgs& args, perception::KeypointLayout layout, int total)
      : args_(args), layout_(layout), total_(total), start_(std::chrono::steady_clock::now()) {}

  void Write(const std::string& name, const PafDecoder::Result& r, Image* image) {
    perception::WriteOpenPoseJson(args_.out + "/" + name + "_keypoints.json", r.people, layout_);
    if (!args_.draw.empty()) {
      perception::DrawSkeletons(r.people, {}, image);
      WritePng(*image, args_.draw + "/" + name + "_pose.png");
    }
    ++frames_;
    people_ += static_cast<int>(r.people.size());
    keypoints_ += CountKeypoints(r.people);
    if (args_.progress_every > 0 && frames_ % args_.progress_every == 0) {
      std::cerr << "pose: frame " << frames_;
      if (total_ > 0) std::cerr << "/" << total_;
      std::cerr << ", " << people_ << " people so far, " << std::fixed << std::setprecision(2)
                << frames_ / ElapsedS() << " frames/s\n"
                << std::defaultfloat;
    }
  }

  void Report(std::ostream& out, const std::string& what, int skipped) const {
    out << "frames:    " << frames_ << " (" << what << ")\n"
        << "people:    " << people_ << " (" << keypoints_ << " keypoints)\n"
        << "time:      " << ElapsedS() << " s (" << frames_ / ElapsedS() << " frames/s)\n"
        << "wrote:     " << frames_ << " x " << args_.out << "/<name>_keypoints.json";
    if (!args_.draw.empty()) out << ", " << frames_ << " x " << args_.draw << "/<name>_pose.png";
    out << "\n";
    if (skipped > 0) out << "skipped:   " << skipped << " entries that are not image files\n";
  }

 private:
  double ElapsedS() const {
    return std::max(
        1e-9, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }

  const PoseArgs& args_;
  perception::KeypointLayout layout_;
  int total_;
  std::chrono::steady_clock::time_point start_;
  int frames_ = 0;
  int people_ = 0;
  int keypoints_ = 0;
};

void PrintPeople(std::ostream& out, const std::string& path, const PafDecoder::Result& r) {
  out << path << ": " << r.people.size() << (r.people.size() == 1 ? " person" : " people") << "\n";
  for (size_t i = 0; i < r.people.size(); ++i) {
    const Skeleton2D& s = r.people[i];
    out << "  person " << i << ": " << s.NumPresent() << " keypoints";
    Eigen::Vector4d box;
    if (perception::BoundingBox(s, &box)) {
      out << std::fixed << std::setprecision(0) << ", box x " << box[0] << "-" << box[2] << " y "
          << box[1] << "-" << box[3] << std::defaultfloat;
    }
    out << "\n";
  }
  out << "decoder: " << r.BriefReport() << "\n";
}

int RunPose(const PoseArgs& args) {
  const int sources = !args.image.empty() + !args.images.empty() + !args.video.empty();
  if (sources != 1)
    throw InputError("pose: give exactly one of --image FILE, --images DIR or --video FILE");
  const perception::KeypointLayout layout = perception::KeypointLayoutFromString(args.layout);
  if (args.image.empty() && args.json) {
    throw InputError(
        "pose: --json prints one image's keypoints; --images and --video write --out DIR");
  }
  if (args.image.empty() && args.out.empty()) {
    throw InputError("pose: --images and --video need --out DIR for the keypoint JSON files");
  }
  if (!args.image.empty() && args.json && !args.out.empty()) {
    throw InputError("pose: --json prints the keypoints; give --json or --out, not both");
  }
  // Inputs first: a wrong path fails before the model is loaded.
  std::vector<std::string> image_paths;
  int skipped = 0;
  if (!args.image.empty()) RequireInputFile(args.image, "image");
  if (!args.images.empty()) image_paths = ListImages(args.images, &skipped);
  if (!args.video.empty()) RequireInputFile(args.video, "video");
  PoseNetwork::Options options;
  options.model_path = args.model.empty() ? DefaultModelPath() : args.model;
  options.prototxt_path = args.prototxt;
  options.num_threads = args.threads;
  ThrowIfInvalid(options, "pose: ");
  RequireInputFile(options.model_path, "model");

  if (!args.image.empty()) {
    Image image = PoseNetwork::ReadImage(args.image);
    PoseNetwork network(options);
    const PafDecoder::Result r = network.Estimate(image);
    if (args.json) {
      std::cout << perception::ToOpenPoseJson(r.people, layout) << "\n";
    } else {
      PrintPeople(std::cout, args.image, r);
    }
    if (!args.out.empty()) {
      MakeFolder(args.out, "--out");
      const std::string path =
          args.out + "/" + fs::path(args.image).stem().string() + "_keypoints.json";
      perception::WriteOpenPoseJson(path, r.people, layout);
      if (!args.json) std::cout << "wrote: " << path << "\n";
    }
    if (!args.draw.empty()) {
      perception::DrawSkeletons(r.people, {}, &image);
      WritePng(image, args.draw);
      if (!args.json) std::cout << "wrote: " << args.draw << "\n";
    }
    return 0;
  }

  MakeFolder(args.out, "--out");
  if (!args.draw.empty()) MakeFolder(args.draw, "--draw");
  if (!args.images.empty()) {
    PoseNetwork network(options);
    FrameSink sink(args, layout, static_cast<int>(image_paths.size()));
    for (const std::string& path : image_paths) {
      Image image = PoseNetwork::ReadImage(path);
      const PafDecoder::Result r = network.Estimate(image);
      sink.Write(fs::path(path).stem().string(), r, &image);
    }
    sink.Report(std::cout, "images of " + args.images, skipped);
    return 0;
  }
  perception::VideoReader video(args.video);
  PoseNetwork network(options);
  FrameSink sink(args, layout, video.declared_frame_count());
  const std::string stem = fs::path(args.video).stem().string();
  Image frame;
  while (video.Read(&frame)) {
    const PafDecoder::Result r = network.Estimate(frame);
    // OpenPose's naming: <video>_<12-digit frame number>_keypoints.json.
    std::ostringstream name;
    name << stem << "_" << std::setw(12) << std::setfill('0') << video.frames_read() - 1;
    sink.Write(name.str(), r, &frame);
  }
  std::ostringstream what;
  what << "video " << args.video << ", " << video.fps() << " fps";
  sink.Report(std::cout, what.str(), 0);
  return 0;
}

}  // namespace

void AddPoseCommand(CLI::App& app, CommandAction* action) {
  auto args = std::make_shared<PoseArgs>();
  CLI::App* cmd = app.add_subcommand(
      "pose", "2D human pose (COCO-18) from images or a video: OpenPose JSON, drawings");
  cmd->add_option("--model",
                  args->model,
                  "pose network: TensorFlow .pb or Caffe .caffemodel (default: "
                  "models/pose/mobilenet_v2_small_graph_opt_opencv_368x432.pb in $BCM_DATA_DIR, "
                  "<prefix>/share/bcm, $BCM_SHARED_DIR, in that order)");
  cmd->add_option("--prototxt", args->prototxt, "the .prototxt of a Caffe --model");
  cmd->add_option("--image", args->image, "one image file");
  cmd->add_option("--images", args->images, "a folder of images (.jpg, .png, ...), in name order");
  cmd->add_option("--video", args->video, "a video file (as OpenCV videoio opens it)");
  cmd->add_flag("--json", args->json, "--image: print the people as OpenPose JSON on stdout");
  cmd->add_option("--out", args->out, "folder for <name>_keypoints.json (one per frame)");
  cmd->add_option("--draw",
                  args->draw,
                  "--image: PNG file with the skeletons drawn; --images/--video: folder for "
                  "<name>_pose.png");
  cmd->add_option("--layout", args->layout, "keypoints written as coco18 or body25")
      ->check(CLI::IsMember({"coco18", "body25"}));
  cmd->add_option("--threads", args->threads, "OpenCV threads (0 = OpenCV's default)")
      ->check(CLI::Range(0, 256));
  cmd->add_option("--progress-every",
                  args->progress_every,
                  "progress line on stderr every N frames (0 = none)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([args, action] { *action = [args] { return RunPose(*args); }; });
}

}  // namespace bcm::tools
