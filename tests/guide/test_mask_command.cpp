// --mask-cmd: an external segmenter's PNG is read back as the garment mask; failures are bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/guide/mask_command.h"
#include "guide/test_segment_util.h"
#include "io/io_test_util.h"

namespace {

std::string error_of(const std::string& cmd, const std::filesystem::path& image) {
  try {
    gg::run_mask_command(cmd, image, {200, 240}, 10.0);
  } catch (const gg::InvalidInputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InvalidInputError for " << cmd;
  return {};
}

TEST(MaskCommand, ProgramOutputIsTheMask) {
  gg::test::TempDir dir;
  const cv::Size size(200, 240);
  const auto poly = gg::test::tshirt_polygon(size.width, size.height);
  cv::Mat truth = gg::test::reference_mask(poly, size);
  cv::Mat written = truth.clone();
  written(cv::Rect(90, 120, 10, 10)).setTo(0);  // a hole: filled
  written(cv::Rect(2, 2, 6, 6)).setTo(255);     // a speck: dropped
  // Half the resolution: resized back to the image's.
  cv::Mat half;
  cv::resize(written, half, {100, 120}, 0, 0, cv::INTER_NEAREST);
  cv::imwrite((dir / "seg.png").string(), half);
  cv::imwrite((dir / "photo.png").string(), cv::Mat(size, CV_8UC3, cv::Scalar::all(255)));

  // `cp` stands in for a segmenter: it is given {out} and writes the mask there.
  const auto r = gg::run_mask_command("cp " + (dir / "seg.png").string() + " {out}",
                                      dir / "photo.png", size, 10.0);
  EXPECT_EQ(r.method, "mask command cp");
  ASSERT_EQ(r.mask.size(), size);
  EXPECT_EQ(r.mask.at<unsigned char>(125, 95), 255);
  EXPECT_EQ(r.mask.at<unsigned char>(4, 4), 0);
  EXPECT_GE(gg::test::mask_iou(r.mask, truth), 0.97);
}

TEST(MaskCommand, FailuresAreBadInput) {
  gg::test::TempDir dir;
  const auto image = dir / "photo.png";
  EXPECT_NE(error_of("true {image} {out}", image).find("exited without writing"), std::string::npos);
  EXPECT_EQ(error_of("false {image} {out}", image).rfind("--mask-cmd: 'false' failed", 0), 0u);
  EXPECT_NE(error_of("cp {image} {out} {prompt}", image).find("prompt"), std::string::npos);
  cv::imwrite((dir / "empty.png").string(), cv::Mat::zeros(240, 200, CV_8U));
  EXPECT_NE(error_of("cp " + (dir / "empty.png").string() + " {out}", image).find("under 0.5%"),
            std::string::npos);
  cv::imwrite((dir / "square.png").string(), cv::Mat(100, 100, CV_8U, cv::Scalar(255)));
  EXPECT_NE(error_of("cp " + (dir / "square.png").string() + " {out}", image).find("unusable mask"),
            std::string::npos);
}

}  // namespace
