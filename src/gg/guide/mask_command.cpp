#include "gg/guide/mask_command.h"

#include <stdlib.h>

#include <system_error>

#include <fmt/core.h>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/process.h"

namespace gg {
namespace fs = std::filesystem;

namespace {

// A directory under the system's temporary directory, removed with everything in it on scope exit.
class ScratchDir {
 public:
  ScratchDir() {
    std::string templ = (fs::temp_directory_path() / "garmentgen-mask-XXXXXX").string();
    if (mkdtemp(templ.data()) == nullptr) {
      throw IoError(fmt::format("{}: cannot create a temporary directory", templ));
    }
    path_ = templ;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

SegmentResult run_mask_command(const std::string& command, const fs::path& image,
                               cv::Size image_size, double timeout_s) {
  ScratchDir scratch;
  const fs::path out_file = scratch.path() / "mask.png";
  const auto argv = substitute_placeholders(split_command(command),
                                            {{"image", image.string()}, {"out", out_file.string()}});
  info("segment: running mask program '{}'", argv.front());
  run_process_checked(argv, timeout_s, "--mask-cmd");
  if (!fs::exists(out_file)) {
    throw InvalidInputError(
        fmt::format("--mask-cmd: '{}' exited without writing {}", argv.front(), out_file.string()));
  }
  SegmentResult r;
  cv::Mat raw;
  try {
    raw = read_mask(out_file, image_size);
  } catch (const Error& e) {
    throw InvalidInputError(fmt::format("--mask-cmd: '{}' wrote an unusable mask: {}", argv.front(), e.what()));
  }
  r.mask = clean_garment_mask(raw);
  r.method = "mask command " + argv.front();
  if (cv::countNonZero(r.mask) < 0.005 * double(r.mask.total())) {
    throw InvalidInputError(fmt::format(
        "--mask-cmd: '{}' wrote a mask covering under 0.5% of the image", argv.front()));
  }
  const int touched = count_touched_borders(r.mask);
  if (touched > 0) {
    r.warnings.push_back(fmt::format("garment touches {} image border{}; it may be cropped",
                                     touched, touched == 1 ? "" : "s"));
  }
  return r;
}

}  // namespace gg
