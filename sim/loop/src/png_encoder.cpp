#include "png_encoder.hpp"

#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <stdexcept>
#include <vector>

namespace trail::loop::detail {
namespace {

void Append(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), length);
}

void Flush(png_structp) {}

// libpng reports errors by longjmp; the message is kept for the exception.
void OnError(png_structp png, png_const_charp message) {
  auto* text = static_cast<std::string*>(png_get_error_ptr(png));
  *text = message ? message : "libpng error";
  png_longjmp(png, 1);
}

void OnWarning(png_structp, png_const_charp) {}

}  // namespace

std::string EncodePng(const cv::Mat& image, PngContent content) {
  const bool colour = image.type() == CV_8UC3;
  if (!colour && image.type() != CV_16UC1) throw std::runtime_error("PNG: only 8-bit BGR or 16-bit grey images");
  std::string out, error;
  out.reserve(static_cast<size_t>(image.total() * image.elemSize() / 4));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, OnError, OnWarning);
  if (!png) throw std::runtime_error("PNG: out of memory");
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows(static_cast<size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) rows[static_cast<size_t>(y)] = const_cast<png_bytep>(image.ptr<png_byte>(y));
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("PNG: " + (error.empty() ? std::string("out of memory") : error));
  }
  png_set_write_fn(png, &out, Append, Flush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows), colour ? 8 : 16,
               colour ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (content == PngContent::kLabels) {
    // "sub" turns a flat run of one colour into zeros, which run-length
    // coding takes whole (a colour's three bytes never repeat byte by byte).
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_strategy(png, Z_RLE);
  } else {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
  }
  png_set_compression_level(png, 1);
  png_write_info(png, info);
  if (colour) png_set_bgr(png);
  if (!colour) png_set_swap(png);  // PNG's 16-bit samples are big-endian
  png_write_image(png, rows.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace trail::loop::detail
