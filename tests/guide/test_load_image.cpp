#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/guide/load_image.h"
#include "gg/io/image_io.h"
#include "io/io_test_util.h"

namespace fs = std::filesystem;

namespace {

using gg::load_garment_image;
using gg::test::TempDir;
using gg::test::write_bytes;

template <typename E, typename F>
std::string expect_throw(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no exception";
  return {};
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

uint32_t crc32(const std::string& s) {
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char ch : s) {
    c ^= ch;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

std::string be32(uint32_t v) {
  return {char(v >> 24), char((v >> 16) & 0xFF), char((v >> 8) & 0xFF), char(v & 0xFF)};
}

std::string png_chunk(const std::string& type, const std::string& data) {
  return be32(uint32_t(data.size())) + type + data + be32(crc32(type + data));
}

TEST(LoadImage, JpegHasNoAlpha) {
  TempDir dir;
  cv::Mat img(30, 50, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::imwrite((dir / "a.jpg").string(), img);
  const auto g = load_garment_image(dir / "a.jpg");
  EXPECT_EQ(g.bgr.cols, 50);
  EXPECT_EQ(g.bgr.rows, 30);
  EXPECT_EQ(g.bgr.type(), CV_8UC3);
  EXPECT_TRUE(g.alpha.empty());
  EXPECT_EQ(g.path, dir / "a.jpg");
  EXPECT_NEAR(g.bgr.at<cv::Vec3b>(15, 25)[1], 200, 4);
}

TEST(LoadImage, RgbaPngKeepsAlphaAndOpaqueAlphaIsDropped) {
  TempDir dir;
  cv::Mat img(40, 60, CV_8UC4, cv::Scalar(255, 255, 255, 0));
  cv::rectangle(img, cv::Rect(10, 5, 20, 30), cv::Scalar(0, 0, 255, 255), cv::FILLED);
  cv::imwrite((dir / "a.png").string(), img);
  const auto g = load_garment_image(dir / "a.png");
  ASSERT_FALSE(g.alpha.empty());
  EXPECT_EQ(g.alpha.size(), g.bgr.size());
  EXPECT_EQ(g.alpha.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(g.alpha), 20 * 30);
  EXPECT_EQ(g.alpha.at<unsigned char>(10, 15), 255);
  EXPECT_EQ(g.bgr.at<cv::Vec3b>(10, 15), cv::Vec3b(0, 0, 255));

  cv::Mat opaque(40, 60, CV_8UC4, cv::Scalar(1, 2, 3, 255));
  cv::imwrite((dir / "o.png").string(), opaque);
  EXPECT_TRUE(load_garment_image(dir / "o.png").alpha.empty());

  cv::Mat deep(40, 60, CV_16UC4, cv::Scalar(0, 65535, 0, 65535));
  deep(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(0, 0, 0, 0));
  cv::imwrite((dir / "d.png").string(), deep);
  const auto d = load_garment_image(dir / "d.png");
  ASSERT_FALSE(d.alpha.empty());
  EXPECT_EQ(d.bgr.type(), CV_8UC3);
  EXPECT_EQ(cv::countNonZero(d.alpha), 40 * 60 - 100);
}

// Hand-written APP1 Exif segment (little-endian TIFF, one IFD entry: Orientation = 6, i.e. the
// stored image must be rotated 90 degrees clockwise for display).
TEST(LoadImage, ExifOrientationIsApplied) {
  TempDir dir;
  cv::Mat img(24, 40, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(img, cv::Rect(0, 0, 10, 8), cv::Scalar(0, 0, 0), cv::FILLED);  // top-left marker
  std::vector<unsigned char> jpg;
  cv::imencode(".jpg", img, jpg, {cv::IMWRITE_JPEG_QUALITY, 95});
  std::string bytes(jpg.begin(), jpg.end());
  const std::string tiff = std::string("II*\0\x08\0\0\0", 8) +  // header, IFD at offset 8
                           std::string("\x01\0", 2) +            // one entry
                           std::string("\x12\x01\x03\0\x01\0\0\0\x06\0\0\0", 12) +
                           std::string("\0\0\0\0", 4);  // no next IFD
  const std::string payload = std::string("Exif\0\0", 6) + tiff;
  const size_t len = payload.size() + 2;
  const std::string app1 = std::string("\xFF\xE1", 2) + char(len >> 8) + char(len & 0xFF) + payload;
  bytes.insert(2, app1);  // right after SOI
  write_bytes(dir / "rot.jpg", bytes);

  const auto g = load_garment_image(dir / "rot.jpg");
  EXPECT_EQ(g.bgr.cols, 24);
  EXPECT_EQ(g.bgr.rows, 40);
  // Rotated clockwise: the stored top-left corner is now the top-right one.
  EXPECT_LT(g.bgr.at<cv::Vec3b>(2, 21)[0], 60);
  EXPECT_GT(g.bgr.at<cv::Vec3b>(2, 2)[0], 200);
  EXPECT_GT(g.bgr.at<cv::Vec3b>(37, 21)[0], 200);
}

TEST(LoadImage, AlphaStaysRegisteredWithColour) {
  TempDir dir;
  cv::Mat img(32, 48, CV_8UC4, cv::Scalar(200, 200, 200, 0));
  img(cv::Rect(30, 4, 12, 20)).setTo(cv::Scalar(0, 0, 0, 255));
  cv::imwrite((dir / "a.png").string(), img);
  const auto g = load_garment_image(dir / "a.png");
  ASSERT_FALSE(g.alpha.empty());
  for (int y = 0; y < g.bgr.rows; ++y) {
    for (int x = 0; x < g.bgr.cols; ++x) {
      ASSERT_EQ(g.alpha.at<unsigned char>(y, x) == 255, g.bgr.at<cv::Vec3b>(y, x)[0] == 0);
    }
  }
}

TEST(LoadImage, MissingFileIsIoError) {
  TempDir dir;
  const auto msg = expect_throw<gg::IoError>([&] { load_garment_image(dir / "nope.png"); });
  EXPECT_EQ(msg.rfind((dir / "nope.png").string(), 0), 0u) << msg;
}

TEST(LoadImage, TextFileIsInvalidInput) {
  TempDir dir;
  write_bytes(dir / "t.png", "this is not a picture\n");
  const auto msg = expect_throw<gg::InvalidInputError>([&] { load_garment_image(dir / "t.png"); });
  EXPECT_EQ(msg.rfind((dir / "t.png").string(), 0), 0u) << msg;
  write_bytes(dir / "e.png", "");
  expect_throw<gg::InvalidInputError>([&] { load_garment_image(dir / "e.png"); });
}

TEST(LoadImage, TinyImageIsRefused) {
  TempDir dir;
  cv::imwrite((dir / "s.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 0, 0)));
  const auto msg = expect_throw<gg::InvalidInputError>([&] { load_garment_image(dir / "s.png"); });
  EXPECT_EQ(msg.rfind((dir / "s.png").string(), 0), 0u) << msg;
  EXPECT_NE(msg.find("8x8"), std::string::npos) << msg;
  cv::imwrite((dir / "thin.png").string(), cv::Mat(15, 400, CV_8UC3, cv::Scalar(0, 0, 0)));
  expect_throw<gg::InvalidInputError>([&] { load_garment_image(dir / "thin.png"); });
  cv::imwrite((dir / "ok.png").string(), cv::Mat(16, 16, CV_8UC3, cv::Scalar(0, 0, 0)));
  EXPECT_EQ(load_garment_image(dir / "ok.png").bgr.rows, 16);
}

TEST(LoadImage, HugeHeaderIsRefusedBeforeDecoding) {
  TempDir dir;
  const std::string ihdr = be32(30000) + be32(30000) + std::string("\x08\x02\0\0\0", 5);
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr) +
                          png_chunk("IDAT", std::string("\x78\x9c\x03\0\0\0\0\x01", 8)) +
                          png_chunk("IEND", "");
  write_bytes(dir / "huge.png", png);
  const auto t0 = std::chrono::steady_clock::now();
  const auto msg =
      expect_throw<gg::InvalidInputError>([&] { load_garment_image(dir / "huge.png"); });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 0.5);
  EXPECT_EQ(msg.rfind((dir / "huge.png").string(), 0), 0u) << msg;
  EXPECT_NE(msg.find("30000x30000"), std::string::npos) << msg;
  EXPECT_NE(msg.find("megapixels"), std::string::npos) << msg;
  EXPECT_GT(read_all(dir / "huge.png").size(), 40u);
}

TEST(LoadImage, HugeJpegHeaderIsRefused) {
  TempDir dir;
  std::vector<unsigned char> jpg;
  cv::imencode(".jpg", cv::Mat(20, 20, CV_8UC3, cv::Scalar(1, 2, 3)), jpg);
  std::string bytes(jpg.begin(), jpg.end());
  const size_t sof = bytes.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  bytes.replace(sof + 5, 4, std::string("\xEA\x60\xEA\x60", 4));  // 60000 x 60000
  write_bytes(dir / "huge.jpg", bytes);
  const auto msg =
      expect_throw<gg::InvalidInputError>([&] { load_garment_image(dir / "huge.jpg"); });
  EXPECT_NE(msg.find("60000x60000"), std::string::npos) << msg;
}

}  // namespace

namespace {

// A textured picture, so that a truncated file really misses image data.
cv::Mat noisy_picture() {
  cv::Mat img(120, 160, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  return img;
}

}  // namespace

// OpenCV decodes truncated files into images with a gray or black remainder (and libjpeg/libpng
// print warnings of their own); they are refused, with nothing printed.
TEST(LoadImage, TruncatedOrCorruptJpegAndPngAreRefused) {
  TempDir dir;
  for (const std::string ext : {".jpg", ".png"}) {
    std::vector<unsigned char> bytes;
    ASSERT_TRUE(cv::imencode(ext, noisy_picture(), bytes));
    const std::string full(bytes.begin(), bytes.end());
    write_bytes(dir / ("ok" + ext), full);
    EXPECT_EQ(load_garment_image(dir / ("ok" + ext)).bgr.cols, 160);
    EXPECT_EQ(gg::read_image(dir / ("ok" + ext)).cols, 160);
    write_bytes(dir / ("half" + ext), full.substr(0, full.size() / 2));
    std::string flipped = full;
    for (std::size_t i = full.size() / 2; i < full.size() / 2 + 64; ++i) flipped[i] = char(flipped[i] ^ 0x5a);
    write_bytes(dir / ("flip" + ext), flipped);
    const std::string kind = ext == ".jpg" ? "corrupt JPEG" : "corrupt PNG";
    for (const std::string name : {"half", "flip"}) {
      const fs::path p = dir / (name + ext);
      testing::internal::CaptureStderr();
      const std::string m = expect_throw<gg::InvalidInputError>([&] { load_garment_image(p); });
      const std::string m2 = expect_throw<gg::InvalidInputError>([&] { gg::read_image(p); });
      const std::string printed = testing::internal::GetCapturedStderr();
      EXPECT_NE(m.find(p.string() + ": " + kind), std::string::npos) << m;
      EXPECT_NE(m2.find(kind), std::string::npos) << m2;
      EXPECT_EQ(printed, "") << "libjpeg/libpng printed on stderr";
    }
  }
}

// A FIFO never has to be opened for reading (it would block until a writer comes).
TEST(LoadImage, AFifoOrADirectoryIsRefusedAtOnce) {
  TempDir dir;
  ASSERT_EQ(mkfifo((dir / "pipe.png").c_str(), 0644), 0);
  EXPECT_NE(expect_throw<gg::IoError>([&] { load_garment_image(dir / "pipe.png"); }).find("not a regular file"),
            std::string::npos);
  fs::create_directory(dir / "dir.png");
  EXPECT_NE(expect_throw<gg::IoError>([&] { load_garment_image(dir / "dir.png"); }).find("dir.png: is a directory"),
            std::string::npos);
}
