// Painters complete a view of a partially textured garment during automatic view selection. The
// classical painter inpaints the missing pixels from the painted ones; the command
// painter hands the view to an external program (e.g. a depth-conditioned image generator) through
// files and reads back its image.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "gg/render/camera.h"

namespace gg {

struct ViewRequest {
  cv::Mat render;     // CV_8UC3 BGR: the partially textured mesh in this view
  cv::Mat mask;       // CV_8U: 255 on pixels of the mesh
  cv::Mat unpainted;  // CV_8U: 255 on mesh pixels whose texels are not painted yet
  cv::Mat depth;      // CV_32F: distance from the eye along the view axis, 0 off the mesh
  std::string prompt;
  Camera camera;
  int index = 0;      // 0-based number of the painted view (for file names)
};

class Painter {
 public:
  virtual ~Painter() = default;
  // Returns the view's completed image: CV_8UC3 of the render's size. Only mesh pixels are used.
  virtual cv::Mat paint(const ViewRequest& request) = 0;
  virtual std::string name() const = 0;
};

// Fills request.unpainted from the painted mesh pixels (onion-peel inpainting: gg_io links only
// OpenCV core/imgproc/imgcodecs, not photo's cv::inpaint). Background pixels
// count as unknown too, so the background colour never bleeds into the garment.
class ClassicalPainter : public Painter {
 public:
  explicit ClassicalPainter(double radius_px = 5.0) : radius_(radius_px) {}
  cv::Mat paint(const ViewRequest& request) override;
  std::string name() const override { return "classical"; }

 private:
  double radius_;
};

// Inpaints `to_fill` (CV_8U, nonzero = unknown) of `image` (CV_8UC3); `known` (CV_8U,
// nonzero = usable) limits the pixels used as sources (empty: every pixel outside to_fill). With
// no known pixel at all the result is uniform gray.
cv::Mat inpaint_classical(const cv::Mat& image, const cv::Mat& to_fill, const cv::Mat& known,
                          double radius_px = 5.0);

// Runs an external program per view. The template is split into words (gg/core/process.h) and
// {render} {mask} {depth} {out} {prompt} are replaced by: the render (PNG), the pixels to paint
// (PNG, white = unpainted mesh pixels), the depth (8-bit PNG, 0 off the mesh, brighter = nearer),
// the image path the program must write, and the prompt. A non-zero exit, a time-out or a missing/
// unreadable output throws InvalidInputError with one line naming the program and the tail of its stderr.
class CommandPainter : public Painter {
 public:
  // option: the command-line option the template came from, named in every error
  // ("--painter-cmd", "--enhance-cmd").
  CommandPainter(std::string command_template, std::filesystem::path work_dir,
                 double timeout_s = 600.0, std::string option = "--painter-cmd");
  cv::Mat paint(const ViewRequest& request) override;
  std::string name() const override { return "command"; }

 private:
  std::string template_;
  std::filesystem::path dir_;
  double timeout_s_;
  std::string option_;
};

// Writes a depth map as 8-bit (0 off the mesh; mesh pixels 64..255, nearest brightest).
cv::Mat depth_to_u8(const cv::Mat& depth, const cv::Mat& mask);

}  // namespace gg
