// PNG variants written with libpng directly: interlaced (Adam7) RGBA, 2-bit palette, 16-bit
// grey + alpha; each read back as the grey value the reader promises. Headers that claim more
// pixels than the reader's memory bound.
#include <gtest/gtest.h>
#include <png.h>
#include <sys/resource.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "shape/image.hpp"
#include "support/scratch.hpp"
#include "synth.hpp"

using namespace grainlab::shape;

namespace {

// A folder in the process's scratch folder (removed at exit).
std::filesystem::path temp_dir(const std::string& name) { return grainlab::test::scratch_dir("shape", name); }
// Writes raw rows (already in PNG byte order) with the given header.
void write_raw_png(const std::filesystem::path& path, int w, int h, int depth, int ctype, int interlace,
                   const std::vector<unsigned char>& data, std::size_t rowbytes,
                   const std::vector<png_color>& palette = {}) {
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop i = png_create_info_struct(p);
  png_init_io(p, f);
  png_set_IHDR(p, i, w, h, depth, ctype, interlace, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (!palette.empty()) png_set_PLTE(p, i, palette.data(), static_cast<int>(palette.size()));
  png_write_info(p, i);
  std::vector<png_bytep> rows(h);
  for (int y = 0; y < h; ++y) rows[y] = const_cast<png_bytep>(&data[y * rowbytes]);
  png_write_image(p, rows.data());
  png_write_end(p, nullptr);
  png_destroy_write_struct(&p, &i);
  std::fclose(f);
}
unsigned luma(unsigned r, unsigned g, unsigned b) { return (299u * r + 587u * g + 114u * b + 500u) / 1000u; }
}  // namespace

TEST(ShapeImage, ReadsInterlacedRgbaPaletteAndGreyAlpha) {
  auto dir = temp_dir("pngvar");
  const int w = 37, h = 23;
  {  // Adam7-interlaced RGBA: alpha ignored, luma of RGB
    std::vector<unsigned char> d(w * h * 4);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        auto* q = &d[(y * w + x) * 4];
        q[0] = static_cast<unsigned char>(x * 6), q[1] = static_cast<unsigned char>(y * 10);
        q[2] = static_cast<unsigned char>((x * y) % 256), q[3] = 128;
      }
    write_raw_png(dir / "rgba_adam7.png", w, h, 8, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_ADAM7, d, w * 4);
    auto r = read_image(dir / "rgba_adam7.png");
    ASSERT_TRUE(r) << r.error().message;
    int bad = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto* q = &d[(y * w + x) * 4];
        bad += r->at(x, y) != luma(q[0], q[1], q[2]);
      }
    EXPECT_EQ(bad, 0);
  }
  {  // 2-bit palette
    const std::vector<png_color> pal{{0, 0, 0}, {255, 0, 0}, {0, 255, 0}, {10, 20, 250}};
    const std::size_t rowbytes = (w * 2 + 7) / 8;
    std::vector<unsigned char> d(rowbytes * h, 0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) d[y * rowbytes + x / 4] |= static_cast<unsigned char>(((x + y) % 4) << (6 - 2 * (x % 4)));
    write_raw_png(dir / "pal2.png", w, h, 2, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE, d, rowbytes, pal);
    auto r = read_image(dir / "pal2.png");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->bit_depth, 8);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto& c = pal[(x + y) % 4];
        ASSERT_EQ(r->at(x, y), luma(c.red, c.green, c.blue)) << x << "," << y;
      }
  }
  {  // 16-bit grey + alpha (big-endian samples)
    std::vector<unsigned char> d(w * h * 4);
    for (int i = 0; i < w * h; ++i) {
      const unsigned v = static_cast<unsigned>(i * 997) % 65536;
      d[4 * i] = static_cast<unsigned char>(v >> 8), d[4 * i + 1] = static_cast<unsigned char>(v & 255);
      d[4 * i + 2] = 0x12, d[4 * i + 3] = 0x34;
    }
    write_raw_png(dir / "ga16.png", w, h, 16, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_INTERLACE_NONE, d, w * 4);
    auto r = read_image(dir / "ga16.png");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->bit_depth, 16);
    for (int i = 0; i < w * h; ++i) ASSERT_EQ(r->pixels[i], static_cast<unsigned>(i * 997) % 65536);
  }
  std::filesystem::remove_all(dir);
}

namespace {
std::uint32_t crc32(const unsigned char* p, std::size_t n, std::uint32_t c = 0xFFFFFFFFu) {
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c;
}
void put32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xFF);
}
void chunk(std::string& s, const char* type, const std::string& data) {
  put32(s, static_cast<std::uint32_t>(data.size()));
  const std::string td = std::string(type, 4) + data;
  s += td;
  put32(s, crc32(reinterpret_cast<const unsigned char*>(td.data()), td.size()) ^ 0xFFFFFFFFu);
}
// A PNG whose IHDR claims w x h 8-bit grey pixels, followed by `idat_bytes` of (not decodable)
// image data: what a damaged or hostile file looks like.
std::string crafted_png(std::uint32_t w, std::uint32_t h, std::size_t idat_bytes) {
  std::string s = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  put32(ihdr, w);
  put32(ihdr, h);
  ihdr += std::string("\x08\x00\x00\x00\x00", 5);  // depth 8, grey, deflate, filter 0, no interlace
  chunk(s, "IHDR", ihdr);
  chunk(s, "IDAT", std::string(idat_bytes, '\0'));
  chunk(s, "IEND", "");
  return s;
}
long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}
}  // namespace

// A header that claims more than max_image_pixels is refused before the pixels are allocated:
// 20000 x 20000 in a 400 kB file would otherwise take 800 MB for the grey image alone.
TEST(ShapeImage, HugeDimensionsAreRefusedBeforeAllocating) {
  auto dir = temp_dir("huge");
  static_assert(max_image_pixels == 100'000'000);
  const long rss0 = peak_rss_kb();
  {
    const auto path = dir / "huge.png";
    const std::string bytes = crafted_png(20000, 20000, 400'000);
    std::ofstream(path, std::ios::binary) << bytes;
    auto r = read_image(path);
    ASSERT_FALSE(r);
    const std::string& m = r.error().message;
    EXPECT_NE(m.find(path.string()), std::string::npos) << m;
    EXPECT_NE(m.find("20000 x 20000 pixels"), std::string::npos) << m;
    EXPECT_NE(m.find("100000000 pixels (max_image_pixels"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string(bytes.size()) + " bytes"), std::string::npos) << m;
  }
  {  // Just over the bound, in a JPEG: a real 16 x 16 JPEG whose frame header is edited.
    GreyImage small(16, 16);
    const auto path = dir / "huge.jpg";
    ASSERT_TRUE(write_jpeg(small, path));
    std::string bytes;
    {
      std::ifstream in(path, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    const auto sof = bytes.find("\xFF\xC0");
    ASSERT_NE(sof, std::string::npos);
    const unsigned h = 10001, w = 10000;  // 100 010 000 pixels
    bytes[sof + 5] = static_cast<char>(h >> 8), bytes[sof + 6] = static_cast<char>(h & 0xFF);
    bytes[sof + 7] = static_cast<char>(w >> 8), bytes[sof + 8] = static_cast<char>(w & 0xFF);
    std::ofstream(path, std::ios::binary) << bytes;
    auto r = read_image(path);
    ASSERT_FALSE(r);
    const std::string& m = r.error().message;
    EXPECT_NE(m.find(path.string()), std::string::npos) << m;
    EXPECT_NE(m.find("JPEG header claims 10000 x 10001 pixels (100010000)"), std::string::npos) << m;
    EXPECT_NE(m.find("100000000 pixels"), std::string::npos) << m;
  }
  // Nothing near the claimed size was allocated (peak resident memory, kB).
  EXPECT_LT(peak_rss_kb() - rss0, 100'000);
  std::filesystem::remove_all(dir);
}
