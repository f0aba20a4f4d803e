#include "gg/io/image_decode.h"

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include <fmt/core.h>
#include <jpeglib.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <png.h>

#include "gg/core/errors.h"

namespace gg {
namespace {

bool is_png(const std::vector<unsigned char>& b) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  return b.size() >= 8 && std::memcmp(b.data(), sig, 8) == 0;
}

bool is_jpeg(const std::vector<unsigned char>& b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }

cv::Mat decode_png(const std::vector<unsigned char>& bytes, const std::string& source, bool keep_alpha) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) {
    const std::string why = image.message;
    png_image_free(&image);
    throw InvalidInputError(fmt::format("{}: corrupt PNG ({})", source, why));
  }
  // Read alpha whenever the file has it: asking libpng to drop it would composite (with gamma
  // conversion) instead of discarding it; the channel is dropped below when not wanted.
  const bool alpha = (image.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  image.format = alpha ? PNG_FORMAT_BGRA : PNG_FORMAT_BGR;
  if (image.width == 0 || image.height == 0 || image.width > 1u << 20 || image.height > 1u << 20 ||
      double(image.width) * image.height > 4e8) {
    png_image_free(&image);
    throw InvalidInputError(fmt::format("{}: PNG of {}x{} pixels is too large", source, image.width, image.height));
  }
  cv::Mat out(int(image.height), int(image.width), alpha ? CV_8UC4 : CV_8UC3);
  const bool ok = png_image_finish_read(&image, nullptr, out.data, png_int_32(out.step[0]), nullptr);
  const std::string why = image.message;
  const bool warned = (image.warning_or_error & PNG_IMAGE_ERROR) != 0;
  png_image_free(&image);
  if (!ok || warned) throw InvalidInputError(fmt::format("{}: corrupt PNG ({})", source, why.empty() ? "truncated" : why));
  if (alpha && !keep_alpha) cv::cvtColor(out, out, cv::COLOR_BGRA2BGR);
  return out;
}

struct JpegErrors {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char first_message[JMSG_LENGTH_MAX] = {};
  int messages = 0;
};

void jpeg_fail(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegErrors*>(cinfo->err);
  if (!e->messages++) cinfo->err->format_message(cinfo, e->first_message);
  std::longjmp(e->jump, 1);
}

void jpeg_note(j_common_ptr cinfo, int level) {
  auto* e = reinterpret_cast<JpegErrors*>(cinfo->err);
  if (level < 0 && !e->messages++) cinfo->err->format_message(cinfo, e->first_message);  // a warning
}

void jpeg_silent(j_common_ptr) {}

// Decodes the whole JPEG once with libjpeg; returns "" when clean, else libjpeg's first complaint
// (errors and warnings: "Premature end of JPEG file", "Corrupt JPEG data: ...").
std::string jpeg_problem(const std::vector<unsigned char>& bytes) {
  jpeg_decompress_struct cinfo;
  JpegErrors err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_fail;
  err.mgr.emit_message = jpeg_note;
  err.mgr.output_message = jpeg_silent;
  // Nothing with a destructor may change between setjmp and a longjmp: the row lives in
  // libjpeg's own pool, released by jpeg_destroy_decompress.
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return err.first_message;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  if (double(cinfo.image_width) * cinfo.image_height > 4e8) {
    jpeg_destroy_decompress(&cinfo);
    return "too large";
  }
  jpeg_start_decompress(&cinfo);
  JSAMPARRAY rows = (*cinfo.mem->alloc_sarray)(reinterpret_cast<j_common_ptr>(&cinfo), JPOOL_IMAGE,
                                                 cinfo.output_width * JDIMENSION(cinfo.output_components), 1);
  while (cinfo.output_scanline < cinfo.output_height) jpeg_read_scanlines(&cinfo, rows, 1);
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return err.messages ? std::string(err.first_message) : std::string();
}

}  // namespace

cv::Mat decode_image_strict(const std::vector<unsigned char>& bytes, const std::string& source,
                            bool keep_alpha) {
  if (bytes.empty()) throw InvalidInputError(fmt::format("{}: not an image (the file is empty)", source));
  if (is_png(bytes)) return decode_png(bytes, source, keep_alpha);
  if (is_jpeg(bytes)) {
    const std::string why = jpeg_problem(bytes);
    if (!why.empty()) throw InvalidInputError(fmt::format("{}: corrupt JPEG ({})", source, why));
  }
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U, const_cast<unsigned char*>(bytes.data()));
  cv::Mat img;
  try {
    img = cv::imdecode(buffer, keep_alpha ? cv::IMREAD_UNCHANGED : cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    img.release();
  }
  if (img.empty()) throw InvalidInputError(fmt::format("{}: not a readable image", source));
  if (img.depth() != CV_8U) {
    cv::Mat o;
    img.convertTo(o, CV_8U, img.depth() == CV_16U ? 1.0 / 257.0 : (img.depth() >= CV_32F ? 255.0 : 1.0));
    img = o;
  }
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  else if (img.channels() == 2) {
    std::vector<cv::Mat> ch;
    cv::split(img, ch);
    std::vector<cv::Mat> bgra = {ch[0], ch[0], ch[0], ch[1]};
    cv::merge(bgra, img);
  }
  if (img.channels() == 4 && !keep_alpha) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  return img;
}

}  // namespace gg
