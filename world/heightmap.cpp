#include "world/heightmap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include <png.h>

#include "common/error.h"

namespace tstsim::world {
namespace {

struct Raw {
  int width = 0;
  int height = 0;
  std::vector<std::uint32_t> values;  // row-major, image row 0 = top
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

Raw read_png(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw InputError(path, "cannot open heightmap file");
  unsigned char sig[8];
  if (std::fread(sig, 1, 8, file.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0) {
    throw InputError(path, "not a PNG file");
  }
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path, "libpng initialisation failed");
  }
  Raw raw;
  std::vector<png_bytep> rows;
  std::vector<unsigned char> data;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path, "corrupt PNG file");
  }
  png_init_io(png, file.get());
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  const int color = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (color != PNG_COLOR_TYPE_GRAY) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(path, "heightmap PNG must be greyscale without alpha (8 or 16 bit)");
  }
  if (depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (depth == 16) png_set_swap(png);  // little-endian host order
  png_read_update_info(png, info);
  raw.width = static_cast<int>(png_get_image_width(png, info));
  raw.height = static_cast<int>(png_get_image_height(png, info));
  const std::size_t rowbytes = png_get_rowbytes(png, info);
  data.resize(rowbytes * raw.height);
  rows.resize(raw.height);
  for (int r = 0; r < raw.height; ++r) rows[r] = data.data() + rowbytes * r;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  raw.values.resize(static_cast<std::size_t>(raw.width) * raw.height);
  for (int r = 0; r < raw.height; ++r) {
    for (int c = 0; c < raw.width; ++c) {
      std::uint32_t v;
      if (depth == 16) {
        std::uint16_t s;
        std::memcpy(&s, rows[r] + 2 * c, 2);
        v = s;
      } else {
        v = rows[r][c];
      }
      raw.values[static_cast<std::size_t>(r) * raw.width + c] = v;
    }
  }
  return raw;
}

Raw read_pgm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open heightmap file");
  std::string magic;
  in >> magic;
  if (magic != "P5" && magic != "P2") throw InputError(path, "not a PGM file (expected P2 or P5)");
  auto next_int = [&](const char* what) {
    // Skip whitespace and comments.
    for (;;) {
      in >> std::ws;
      if (in.peek() == '#') {
        std::string line;
        std::getline(in, line);
      } else {
        break;
      }
    }
    long v = -1;
    if (!(in >> v) || v < 0) throw InputError(path, std::string("bad PGM header: ") + what);
    return v;
  };
  Raw raw;
  raw.width = static_cast<int>(next_int("width"));
  raw.height = static_cast<int>(next_int("height"));
  const long maxval = next_int("maxval");
  if (maxval < 1 || maxval > 65535) throw InputError(path, "PGM maxval must be 1..65535");
  raw.values.resize(static_cast<std::size_t>(raw.width) * raw.height);
  if (magic == "P2") {
    for (auto& v : raw.values) v = static_cast<std::uint32_t>(next_int("pixel"));
  } else {
    in.get();  // single whitespace after maxval
    const int bytes = maxval > 255 ? 2 : 1;
    std::vector<unsigned char> buf(raw.values.size() * bytes);
    if (!in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size()))) {
      throw InputError(path, "PGM pixel data truncated");
    }
    for (std::size_t k = 0; k < raw.values.size(); ++k) {
      raw.values[k] = bytes == 2 ? (std::uint32_t{buf[2 * k]} << 8) | buf[2 * k + 1] : buf[k];
    }
  }
  return raw;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

}  // namespace

Heightmap::Heightmap(int width, int height, std::vector<double> heights_m, double metres_per_pixel,
                     Vec2 origin)
    : width_(width),
      height_(height),
      metres_per_pixel_(metres_per_pixel),
      origin_(origin),
      heights_(std::move(heights_m)) {
  if (width < 2 || height < 2) throw InputError("heightmap", "needs at least 2x2 samples");
  if (!(metres_per_pixel > 0.0)) throw InputError("heightmap", "metres_per_pixel must be > 0");
  TSTSIM_DEMAND(heights_.size() == static_cast<std::size_t>(width) * height);
  const auto [lo, hi] = std::minmax_element(heights_.begin(), heights_.end());
  min_h_ = *lo;
  max_h_ = *hi;
}

Heightmap Heightmap::load(const std::string& path, const HeightmapSpec& spec) {
  if (!(spec.metres_per_pixel > 0.0)) throw InputError(path, "metres_per_pixel must be > 0");
  if (!(spec.height_scale > 0.0)) throw InputError(path, "height_scale must be > 0");
  Raw raw = (ends_with(path, ".pgm") || ends_with(path, ".pnm")) ? read_pgm(path) : read_png(path);
  if (raw.width < 2 || raw.height < 2)
    throw InputError(path, "heightmap needs at least 2x2 pixels");
  std::vector<double> h(raw.values.size());
  for (int r = 0; r < raw.height; ++r) {
    const int j = raw.height - 1 - r;  // top image row is north
    for (int i = 0; i < raw.width; ++i) {
      h[static_cast<std::size_t>(j) * raw.width + i] =
          spec.height_offset +
          spec.height_scale * raw.values[static_cast<std::size_t>(r) * raw.width + i];
    }
  }
  return Heightmap(raw.width, raw.height, std::move(h), spec.metres_per_pixel, spec.origin);
}

void Heightmap::save_png16(const std::string& path, double height_scale,
                           double height_offset) const {
  TSTSIM_DEMAND(height_scale > 0.0);
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) throw InputError(path, "cannot write heightmap file");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw InputError(path, "libpng initialisation failed");
  }
  std::vector<unsigned char> data(static_cast<std::size_t>(width_) * height_ * 2);
  for (int r = 0; r < height_; ++r) {
    const int j = height_ - 1 - r;
    for (int i = 0; i < width_; ++i) {
      const double raw = std::round((at(i, j) - height_offset) / height_scale);
      const auto v = static_cast<std::uint16_t>(std::clamp(raw, 0.0, 65535.0));
      unsigned char* p = data.data() + (static_cast<std::size_t>(r) * width_ + i) * 2;
      p[0] = static_cast<unsigned char>(v >> 8);  // PNG is big-endian
      p[1] = static_cast<unsigned char>(v & 0xff);
    }
  }
  std::vector<png_bytep> rows(height_);
  for (int r = 0; r < height_; ++r)
    rows[r] = data.data() + static_cast<std::size_t>(r) * width_ * 2;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw InputError(path, "PNG write failed");
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, width_, height_, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

bool Heightmap::contains(double x, double y) const {
  return x >= origin_.x && y >= origin_.y && x <= origin_.x + size_x() && y <= origin_.y + size_y();
}

double Heightmap::ground_height(double x, double y) const {
  const double fx = std::clamp((x - origin_.x) / metres_per_pixel_, 0.0, width_ - 1.0);
  const double fy = std::clamp((y - origin_.y) / metres_per_pixel_, 0.0, height_ - 1.0);
  const int i0 = std::min(static_cast<int>(fx), width_ - 2);
  const int j0 = std::min(static_cast<int>(fy), height_ - 2);
  const double tx = fx - i0;
  const double ty = fy - j0;
  const double h00 = at(i0, j0), h10 = at(i0 + 1, j0);
  const double h01 = at(i0, j0 + 1), h11 = at(i0 + 1, j0 + 1);
  return (h00 * (1 - tx) + h10 * tx) * (1 - ty) + (h01 * (1 - tx) + h11 * tx) * ty;
}

double Heightmap::max_height_near(double x, double y, double radius) const {
  const auto idx = [&](double v, double o, int n) {
    return std::clamp(static_cast<int>(std::floor((v - o) / metres_per_pixel_)), 0, n - 1);
  };
  const int i0 = idx(x - radius, origin_.x, width_), i1 = idx(x + radius, origin_.x, width_) + 1;
  const int j0 = idx(y - radius, origin_.y, height_), j1 = idx(y + radius, origin_.y, height_) + 1;
  double m = -1e300;
  for (int j = j0; j <= std::min(j1, height_ - 1); ++j) {
    for (int i = i0; i <= std::min(i1, width_ - 1); ++i) m = std::max(m, at(i, j));
  }
  return m;
}

}  // namespace tstsim::world
