#include "shape/image.hpp"

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <system_error>

#include <jpeglib.h>
#include <png.h>

namespace grainlab::shape {
namespace fs = std::filesystem;

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

std::uint16_t luma(unsigned r, unsigned g, unsigned b) {
  // Rec. 601 weights; integer arithmetic with rounding (weights sum to 1000).
  return static_cast<std::uint16_t>((299u * r + 587u * g + 114u * b + 500u) / 1000u);
}

// ---------------------------------------------------------------- PNG
struct PngErr {
  std::jmp_buf jump;
  char message[256] = {0};
  bool too_large = false;  ///< the header's dimensions exceed max_image_pixels (in out.width/height)
};

bool too_many_pixels(std::uint64_t w, std::uint64_t h) { return w * h > max_image_pixels; }

void png_error_fn(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngErr*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", msg);
  std::longjmp(e->jump, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

// All libpng calls live here; C++ objects with destructors are created before setjmp only.
bool read_png_raw(std::FILE* f, PngErr& err, GreyImage& out, std::vector<std::uint8_t>& row_buf) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
  if (!png) {
    std::snprintf(err.message, sizeof err.message, "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(err.jump)) {
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    return false;
  }
  png_init_io(png, f);
  png_set_user_limits(png, 1u << 16, 1u << 16);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info);
  const png_uint_32 h = png_get_image_height(png, info);
  if (too_many_pixels(w, h)) {  // before any pixel memory is allocated
    out.width = static_cast<int>(w);
    out.height = static_cast<int>(h);
    err.too_large = true;
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  const int depth = png_get_bit_depth(png, info);
  const int ctype = png_get_color_type(png, info);
  if (ctype == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (ctype == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (ctype & PNG_COLOR_MASK_ALPHA || png_get_valid(png, info, PNG_INFO_tRNS)) png_set_strip_alpha(png);
  if (depth == 16) png_set_swap(png);  // little-endian 16-bit samples in memory
  const int passes = png_set_interlace_handling(png);  // before png_read_update_info
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int out_depth = png_get_bit_depth(png, info);
  const std::size_t rowbytes = png_get_rowbytes(png, info);
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.bit_depth = out_depth == 16 ? 16 : 8;
  out.max_value = out_depth == 16 ? 65535 : 255;
  out.pixels.assign(static_cast<std::size_t>(w) * h, 0);
  // Non-interlaced: one row buffer, converted row by row. Interlaced (Adam7): libpng combines the
  // passes into whole rows, so the raw image is kept whole until the last pass.
  const std::size_t rows_kept = passes > 1 ? h : 1;
  row_buf.resize(rowbytes * rows_kept);
  auto convert_row = [&](const std::uint8_t* src, std::uint16_t* dst) {
    for (png_uint_32 x = 0; x < w; ++x) {
      unsigned v[3] = {0, 0, 0};
      for (int c = 0; c < channels && c < 3; ++c) {
        if (out_depth == 16) {
          std::uint16_t s;
          std::memcpy(&s, &src[(x * channels + c) * 2], 2);
          v[c] = s;
        } else {
          v[c] = src[x * channels + c];
        }
      }
      dst[x] = channels >= 3 ? luma(v[0], v[1], v[2]) : static_cast<std::uint16_t>(v[0]);
    }
  };
  for (int pass = 0; pass < passes; ++pass) {
    for (png_uint_32 y = 0; y < h; ++y) {
      std::uint8_t* raw = &row_buf[(passes > 1 ? y : 0) * rowbytes];
      png_read_row(png, raw, nullptr);
      if (passes == 1) convert_row(raw, &out.pixels[static_cast<std::size_t>(y) * w]);
    }
  }
  if (passes > 1)
    for (png_uint_32 y = 0; y < h; ++y)
      convert_row(&row_buf[y * rowbytes], &out.pixels[static_cast<std::size_t>(y) * w]);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

// ---------------------------------------------------------------- JPEG
struct JpegErr {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {0};
  bool corrupt = false;    ///< libjpeg warned about corrupt or truncated data
  bool too_large = false;  ///< the header's dimensions exceed max_image_pixels (in out.width/height)
};

void jpeg_error_exit_fn(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegErr*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}
// Warnings (level -1) report corrupt or truncated data, which libjpeg would otherwise paper over
// with grey: keep the first one and fail after decoding.
void jpeg_emit_fn(j_common_ptr cinfo, int level) {
  auto* e = reinterpret_cast<JpegErr*>(cinfo->err);
  if (level < 0 && !e->corrupt) {
    (*cinfo->err->format_message)(cinfo, e->message);
    e->corrupt = true;
  }
}

bool read_jpeg_raw(std::FILE* f, JpegErr& err, GreyImage& out, std::vector<std::uint8_t>& row_buf) {
  jpeg_decompress_struct cinfo;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_error_exit_fn;
  err.mgr.emit_message = jpeg_emit_fn;
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_stdio_src(&cinfo, f);
  jpeg_read_header(&cinfo, TRUE);
  if (too_many_pixels(cinfo.image_width, cinfo.image_height)) {  // before libjpeg's buffers and ours
    out.width = static_cast<int>(cinfo.image_width);
    out.height = static_cast<int>(cinfo.image_height);
    err.too_large = true;
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  cinfo.out_color_space = JCS_GRAYSCALE;  // libjpeg converts YCbCr/RGB to luma (Rec. 601)
  jpeg_start_decompress(&cinfo);
  const auto w = cinfo.output_width, h = cinfo.output_height;
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.bit_depth = 8;
  out.max_value = 255;
  out.pixels.assign(static_cast<std::size_t>(w) * h, 0);
  row_buf.resize(static_cast<std::size_t>(w) * cinfo.output_components);
  while (cinfo.output_scanline < h) {
    const auto y = cinfo.output_scanline;
    JSAMPROW row = row_buf.data();
    jpeg_read_scanlines(&cinfo, &row, 1);
    for (unsigned x = 0; x < w; ++x)
      out.pixels[static_cast<std::size_t>(y) * w + x] = row_buf[x * cinfo.output_components];
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return !err.corrupt;
}

}  // namespace

Expected<GreyImage> read_image(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return make_error("{}: no such file", path.string());
  if (fs::is_directory(path, ec)) return make_error("{}: is a folder, expected a PNG or JPEG image", path.string());
  const auto size = fs::file_size(path, ec);
  if (ec) return make_error("{}: cannot read: {}", path.string(), ec.message());
  if (size == 0) return make_error("{}: empty file (0 bytes), expected a PNG or JPEG image", path.string());
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) return make_error("{}: cannot open: {}", path.string(), std::strerror(errno));
  unsigned char sig[8] = {0};
  const std::size_t n = std::fread(sig, 1, 8, f.get());
  std::rewind(f.get());
  GreyImage img;
  std::vector<std::uint8_t> row_buf;
  auto too_large = [&](const char* kind) {
    return make_error(
        "{}: the {} header claims {} x {} pixels ({}), more than the {} pixels (max_image_pixels, "
        "docs/shape.md) grainlab reads; the file has {} bytes. Crop or downscale the image",
        path.string(), kind, img.width, img.height,
        static_cast<std::uint64_t>(img.width) * static_cast<std::uint64_t>(img.height), max_image_pixels, size);
  };
  if (n >= 8 && png_sig_cmp(sig, 0, 8) == 0) {
    PngErr err;
    if (!read_png_raw(f.get(), err, img, row_buf)) {
      if (err.too_large) return too_large("PNG");
      return make_error("{}: unreadable PNG ({}): the file is damaged or truncated", path.string(), err.message);
    }
  } else if (n >= 3 && sig[0] == 0xFF && sig[1] == 0xD8 && sig[2] == 0xFF) {
    JpegErr err;
    if (!read_jpeg_raw(f.get(), err, img, row_buf)) {
      if (err.too_large) return too_large("JPEG");
      return make_error("{}: unreadable JPEG ({}): the file is damaged or truncated", path.string(), err.message);
    }
  } else {
    return make_error("{}: not a PNG or JPEG image (unrecognised file signature)", path.string());
  }
  if (img.width <= 0 || img.height <= 0)
    return make_error("{}: image has zero size ({}x{} pixels)", path.string(), img.width, img.height);
  return img;
}

namespace {

bool write_png_raw(std::FILE* f, PngErr& err, int w, int h, int depth, int ctype, int channels,
                   const std::vector<std::uint8_t>& data) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(err.jump)) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), depth, ctype,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);  // fast: overlays are large, checked by eye
  png_write_info(png, info);
  const std::size_t rowbytes = static_cast<std::size_t>(w) * channels * (depth / 8);
  for (int y = 0; y < h; ++y)
    png_write_row(png, const_cast<png_bytep>(&data[static_cast<std::size_t>(y) * rowbytes]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

Expected<void> write_png_bytes(const fs::path& path, int w, int h, int depth, int ctype, int channels,
                               const std::vector<std::uint8_t>& data) {
  if (w <= 0 || h <= 0) return make_error("{}: cannot write an image of zero size", path.string());
  fs::path tmp = path;
  tmp += ".tmp";
  {
    FilePtr f(std::fopen(tmp.c_str(), "wb"));
    if (!f) return make_error("cannot write '{}': {}", tmp.string(), std::strerror(errno));
    PngErr err;
    if (!write_png_raw(f.get(), err, w, h, depth, ctype, channels, data))
      return make_error("cannot write PNG '{}': {}", path.string(), err.message);
    if (std::fflush(f.get()) != 0) return make_error("write failed for '{}'", tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return make_error("cannot rename '{}' to '{}': {}", tmp.string(), path.string(), ec.message());
  return {};
}

bool write_jpeg_raw(std::FILE* f, JpegErr& err, int w, int h, int comps, int quality,
                    const std::vector<std::uint8_t>& data) {
  jpeg_compress_struct cinfo;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_error_exit_fn;
  err.mgr.emit_message = jpeg_emit_fn;
  if (setjmp(err.jump)) {
    jpeg_destroy_compress(&cinfo);
    return false;
  }
  jpeg_create_compress(&cinfo);
  jpeg_stdio_dest(&cinfo, f);
  cinfo.image_width = static_cast<JDIMENSION>(w);
  cinfo.image_height = static_cast<JDIMENSION>(h);
  cinfo.input_components = comps;
  cinfo.in_color_space = comps == 1 ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, quality, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(&data[static_cast<std::size_t>(cinfo.next_scanline) * w * comps]);
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  return true;
}

Expected<void> write_jpeg_bytes(const fs::path& path, int w, int h, int comps, int quality,
                                const std::vector<std::uint8_t>& data) {
  if (w <= 0 || h <= 0) return make_error("{}: cannot write an image of zero size", path.string());
  if (quality < 1 || quality > 100) return make_error("JPEG quality {} is outside 1..100", quality);
  fs::path tmp = path;
  tmp += ".tmp";
  {
    FilePtr f(std::fopen(tmp.c_str(), "wb"));
    if (!f) return make_error("cannot write '{}': {}", tmp.string(), std::strerror(errno));
    JpegErr err;
    if (!write_jpeg_raw(f.get(), err, w, h, comps, quality, data))
      return make_error("cannot write JPEG '{}': {}", path.string(), err.message);
    if (std::fflush(f.get()) != 0) return make_error("write failed for '{}'", tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return make_error("cannot rename '{}' to '{}': {}", tmp.string(), path.string(), ec.message());
  return {};
}

}  // namespace

Expected<void> write_png(const GreyImage& image, const fs::path& path) {
  const int bytes = image.bit_depth == 16 ? 2 : 1;
  std::vector<std::uint8_t> data(image.pixels.size() * bytes);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    if (bytes == 2) {  // PNG stores 16-bit samples big-endian
      data[2 * i] = static_cast<std::uint8_t>(image.pixels[i] >> 8);
      data[2 * i + 1] = static_cast<std::uint8_t>(image.pixels[i] & 0xFF);
    } else {
      data[i] = static_cast<std::uint8_t>(image.pixels[i]);
    }
  }
  return write_png_bytes(path, image.width, image.height, image.bit_depth == 16 ? 16 : 8,
                         PNG_COLOR_TYPE_GRAY, 1, data);
}

Expected<void> write_png(const RgbImage& image, const fs::path& path) {
  return write_png_bytes(path, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, 3, image.rgb);
}

Expected<void> write_jpeg(const GreyImage& image, const fs::path& path, int quality) {
  std::vector<std::uint8_t> data(image.pixels.size());
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = image.bit_depth == 16 ? static_cast<std::uint8_t>((image.pixels[i] + 128u) / 257u)
                                    : static_cast<std::uint8_t>(image.pixels[i]);
  return write_jpeg_bytes(path, image.width, image.height, 1, quality, data);
}

Expected<void> write_jpeg(const RgbImage& image, const fs::path& path, int quality) {
  return write_jpeg_bytes(path, image.width, image.height, 3, quality, image.rgb);
}

}  // namespace grainlab::shape
