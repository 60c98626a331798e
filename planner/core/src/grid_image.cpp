// PGM and PNG decoding for map_server grids (docs/grids.md §2). Samples are put on the
// 16-bit scale of GraphicsMagick's Q16 quanta, the scale nav2's map_server computes on.
#include "grid_image.hpp"

#include <fmt/core.h>
#include <png.h>
#include <algorithm>
#include <climits>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace omniplan::grid_io {

namespace {

namespace fs = std::filesystem;

const std::string kPngSignature("\x89PNG\r\n\x1a\n", 8);

enum class ImageKind { kPgmAscii, kPgmBinary, kPng };

// The kind of image by its first bytes; InputError for anything else.
ImageKind imageKind(const std::string& bytes, const std::string& name, const InputField& field) {
  if (bytes.size() >= 2 && bytes[0] == 'P' && bytes[1] == '2') return ImageKind::kPgmAscii;
  if (bytes.size() >= 2 && bytes[0] == 'P' && bytes[1] == '5') return ImageKind::kPgmBinary;
  if (bytes.size() >= 4 && bytes.compare(0, 4, kPngSignature, 0, 4) == 0) return ImageKind::kPng;
  if (bytes.empty()) throw InputError(field, "'" + name + "' is empty, not a PGM or PNG image");
  throw InputError(field, "'" + name + "' is neither a PGM (P2, P5) nor a PNG image (it begins " +
                              "with '" + bytes.substr(0, std::min<std::size_t>(bytes.size(), 4)) +
                              "')");
}

void checkCells(std::uint64_t width, std::uint64_t height, const std::string& name,
                const InputField& field, std::uint64_t max_cells) {
  // width, height < 2^32, so the product does not overflow.
  if (width * height > max_cells)
    throw InputError(field, fmt::format("'{}' is {} × {} = {} cells, above the limit of {} cells "
                                        "(GridLoadLimits::max_cells)",
                                        name, width, height, width * height, max_cells));
}

// ---- PGM (netpbm): "P5" or "P2", width, height, maxval, separated by white space and
// '#' comments; P5: one white-space character, then the samples, 1 byte each (maxval < 256) or
// 2 bytes big-endian; P2: decimal samples separated by white space. ----

bool isPgmSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

class PgmReader {
 public:
  PgmReader(const std::string& bytes, const std::string& name, const InputField& field)
      : bytes_(bytes), name_(name), field_(field) {}

  GridImage read(std::uint64_t max_cells) {
    const bool ascii = bytes_[1] == '2';
    const int width = headerNumber("width", INT_MAX);
    const int height = headerNumber("height", INT_MAX);
    const int maxval = headerNumber("maxval", 65535);
    checkCells(std::uint64_t(width), std::uint64_t(height), name_, field_, max_cells);
    GridImage image;
    image.width = width;
    image.height = height;
    // The 16-bit quantum of each sample value.
    lut_.resize(std::size_t(maxval) + 1);
    for (std::uint32_t v = 0; v <= std::uint32_t(maxval); ++v)
      lut_[v] = static_cast<std::uint16_t>((v * 65535u + std::uint32_t(maxval) / 2) /
                                           std::uint32_t(maxval));
    const std::uint64_t count = std::uint64_t(width) * std::uint64_t(height);
    image.samples = ascii ? asciiSamples(image, count) : binarySamples(image, count, maxval);
    return image;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(field_, "bad PGM header in '" + name_ + "': " + what);
  }
  std::string found() const {
    return i_ == bytes_.size() ? "the end of the file" : "'" + std::string(1, bytes_[i_]) + "'";
  }
  // Skips white space and comments; whether there was any.
  bool skipSpace() {
    const std::size_t start = i_;
    while (i_ < bytes_.size()) {
      if (bytes_[i_] == '#') {
        while (i_ < bytes_.size() && bytes_[i_] != '\n' && bytes_[i_] != '\r') ++i_;
      } else if (isPgmSpace(bytes_[i_])) {
        ++i_;
      } else {
        break;
      }
    }
    return i_ > start;
  }
  // A decimal number of at most `max`, at least 1, after white space.
  int headerNumber(const std::string& what, int max) {
    if (!skipSpace()) fail("expected white space before the " + what + ", found " + found());
    std::uint64_t value = 0;
    const std::size_t start = i_;
    while (i_ < bytes_.size() && bytes_[i_] >= '0' && bytes_[i_] <= '9') {
      value = std::min<std::uint64_t>(value * 10 + std::uint64_t(bytes_[i_] - '0'), 1ull << 40);
      ++i_;
    }
    if (i_ == start) fail("expected the " + what + ", found " + found());
    if (value > std::uint64_t(max))
      fail("the " + what + " " + bytes_.substr(start, std::min<std::size_t>(i_ - start, 20)) +
           " is above " + std::to_string(max));
    if (value == 0) fail("the " + what + " must be at least 1");
    return static_cast<int>(value);
  }
  [[noreturn]] void aboveMaxval(std::uint64_t k, std::uint64_t v, const GridImage& image) const {
    throw InputError(field_,
                     fmt::format("sample {} of '{}' (column {}, row {} from the top) is {}, "
                                 "above maxval {}",
                                 k, name_, k % std::uint64_t(image.width),
                                 k / std::uint64_t(image.width), v, lut_.size() - 1));
  }

  std::vector<std::uint16_t> binarySamples(const GridImage& image, std::uint64_t count,
                                           int maxval) {
    if (i_ == bytes_.size() || !isPgmSpace(bytes_[i_]))
      fail("expected one white-space character after maxval, found " + found());
    ++i_;
    const std::uint64_t size = maxval > 255 ? 2 : 1;
    const std::uint64_t expected = count * size, available = bytes_.size() - i_;
    if (available != expected)
      throw InputError(
          field_,
          fmt::format("{} in '{}': expected {} bytes ({} × {} pixels × {} byte{}), found {}",
                      available < expected ? "truncated pixel data" : "pixel data size mismatch",
                      name_, expected, image.width, image.height, size, size == 1 ? "" : "s",
                      available) +
              (available > expected ? " (bytes after the image)" : ""));
    std::vector<std::uint16_t> samples(count);
    const auto* p = reinterpret_cast<const unsigned char*>(bytes_.data() + i_);
    const std::uint32_t max = std::uint32_t(maxval);
    if (size == 1) {
      for (std::uint64_t k = 0; k < count; ++k) {
        if (p[k] > max) aboveMaxval(k, p[k], image);
        samples[k] = lut_[p[k]];
      }
    } else {
      for (std::uint64_t k = 0; k < count; ++k) {
        const std::uint32_t v = (std::uint32_t(p[2 * k]) << 8) | p[2 * k + 1];
        if (v > max) aboveMaxval(k, v, image);
        samples[k] = lut_[v];
      }
    }
    return samples;
  }

  std::vector<std::uint16_t> asciiSamples(const GridImage& image, std::uint64_t count) {
    std::vector<std::uint16_t> samples;
    // At most one sample per two bytes: the reservation is bounded by the file's size.
    samples.reserve(std::min<std::uint64_t>(count, (bytes_.size() - i_) / 2 + 1));
    while (true) {
      skipSpace();
      if (i_ == bytes_.size()) break;
      const std::size_t start = i_;
      std::uint64_t v = 0;
      while (i_ < bytes_.size() && bytes_[i_] >= '0' && bytes_[i_] <= '9')
        v = std::min<std::uint64_t>(v * 10 + std::uint64_t(bytes_[i_++] - '0'), 1ull << 40);
      if (i_ == start || (i_ < bytes_.size() && !isPgmSpace(bytes_[i_]) && bytes_[i_] != '#'))
        throw InputError(field_, fmt::format("bad sample {} in '{}': expected a decimal number, "
                                             "found {}",
                                             samples.size(), name_, found()));
      if (samples.size() == count)
        throw InputError(field_, fmt::format("pixel data size mismatch in '{}': expected {} "
                                             "samples ({} × {}), found more",
                                             name_, count, image.width, image.height));
      if (v >= lut_.size()) aboveMaxval(samples.size(), v, image);
      samples.push_back(lut_[v]);
    }
    if (samples.size() < count)
      throw InputError(field_,
                       fmt::format("truncated pixel data in '{}': expected {} samples "
                                   "({} × {}), found {}",
                                   name_, count, image.width, image.height, samples.size()));
    return samples;
  }

  const std::string& bytes_;
  const std::string& name_;
  const InputField& field_;
  std::size_t i_ = 2;  // after the magic number
  std::vector<std::uint16_t> lut_;
};

// ---- PNG through libpng. libpng reports errors by longjmp, so the two functions that call it
// (pngReadHeader, pngReadRows) hold no C++ object, and nothing is allocated between their setjmp
// and the calls: the jump skips only libpng's frames and the callbacks below. ----

struct PngState {
  const unsigned char* data;
  std::size_t size, offset;
  char message[256];
};

void pngReadData(png_structp png, png_bytep out, png_size_t n) {
  auto* s = static_cast<PngState*>(png_get_io_ptr(png));
  if (n > s->size - s->offset) png_error(png, "the file ends inside the PNG data (truncated)");
  std::memcpy(out, s->data + s->offset, n);
  s->offset += n;
}

void pngError(png_structp png, png_const_charp message) {
  auto* s = static_cast<PngState*>(png_get_error_ptr(png));
  std::snprintf(s->message, sizeof s->message, "%s", message);
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}  // ancillary trouble: libpng carries on

struct PngHeader {
  png_uint_32 width, height;
  int file_channels, file_depth;  // as stored (a palette image has 1 channel)
  int channels, depth;            // after the expansions: 1…4 channels of 8 or 16 bits
  png_size_t row_bytes;
};

// Signature, IHDR and the expansions to 8 or 16 bits per channel: a palette to RGB, gray below
// 8 bits to 8, tRNS to an alpha channel (GraphicsMagick reads a tRNS image as one with alpha).
void pngHeaderSteps(png_structp png, png_infop info, PngHeader* header) {
  png_read_info(png, info);
  header->file_channels = png_get_channels(png, info);
  header->file_depth = png_get_bit_depth(png, info);
  const int color = png_get_color_type(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && header->file_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  header->width = png_get_image_width(png, info);
  header->height = png_get_image_height(png, info);
  header->channels = png_get_channels(png, info);
  header->depth = png_get_bit_depth(png, info);
  header->row_bytes = png_get_rowbytes(png, info);
}

bool pngReadHeader(png_structp png, png_infop info, PngHeader* header) {
  if (setjmp(png_jmpbuf(png))) return false;
  pngHeaderSteps(png, info, header);
  return true;
}

bool pngReadRows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);  // the chunks after the pixels, to IEND, CRCs checked
  return true;
}

// The bytes of the IDAT chunks present in the file (a chunk cut short counts what is there).
std::uint64_t compressedBytes(const std::string& bytes) {
  std::uint64_t total = 0;
  std::size_t offset = 8;
  while (offset + 8 <= bytes.size()) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + offset);
    const std::uint64_t length = (std::uint64_t(p[0]) << 24) | (std::uint64_t(p[1]) << 16) |
                                 (std::uint64_t(p[2]) << 8) | p[3];
    if (std::memcmp(p + 4, "IDAT", 4) == 0)
      total += std::min<std::uint64_t>(length, bytes.size() - offset - 8);
    if (length + 12 > bytes.size() - offset) break;
    offset += static_cast<std::size_t>(length) + 12;
  }
  return total;
}

struct PngGuard {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngGuard() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

GridImage decodePng(const std::string& bytes, const std::string& name, const InputField& field,
                    std::uint64_t max_cells) {
  PngState state{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0, {}};
  const auto failed = [&] {
    return InputError(field, "cannot decode PNG '" + name + "': " + state.message);
  };
  PngGuard guard;
  guard.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, pngError, pngWarning);
  if (guard.png) guard.info = png_create_info_struct(guard.png);
  if (!guard.png || !guard.info) throw InputError(field, "cannot decode PNG '" + name + "'");
  png_set_read_fn(guard.png, &state, pngReadData);
  PngHeader h{};
  if (!pngReadHeader(guard.png, guard.info, &h)) throw failed();
  checkCells(h.width, h.height, name, field, max_cells);
  // Deflate expands at most 1032 times: data too short to hold the pixels is refused before
  // they are allocated.
  const std::uint64_t raw_bytes =
      std::uint64_t(h.width) * h.height * std::uint64_t(h.file_channels * h.file_depth) / 8;
  if (compressedBytes(bytes) * 1032 + 4096 < raw_bytes)
    throw InputError(field, fmt::format("cannot decode PNG '{}': its compressed pixel data ({} "
                                        "bytes) cannot hold {} × {} pixels (truncated)",
                                        name, compressedBytes(bytes), h.width, h.height));
  std::vector<png_byte> pixels(h.row_bytes * h.height);
  std::vector<png_bytep> rows(h.height);
  for (png_uint_32 r = 0; r < h.height; ++r) rows[r] = pixels.data() + r * h.row_bytes;
  if (!pngReadRows(guard.png, guard.info, rows.data())) throw failed();
  GridImage image;
  image.width = static_cast<int>(h.width);
  image.height = static_cast<int>(h.height);
  image.channels = h.channels;
  image.samples.resize(std::size_t(h.width) * h.height * std::size_t(h.channels));
  const std::size_t per_row = std::size_t(h.width) * std::size_t(h.channels);
  for (png_uint_32 r = 0; r < h.height; ++r) {
    const png_byte* p = rows[r];
    std::uint16_t* out = image.samples.data() + r * per_row;
    for (std::size_t k = 0; k < per_row; ++k)
      out[k] = h.depth == 16 ? static_cast<std::uint16_t>((p[2 * k] << 8) | p[2 * k + 1])
                             : static_cast<std::uint16_t>(p[k] * 257);
  }
  return image;
}

// No image of `max_cells` pixels needs more bytes than this: 8 a pixel (RGBA at 16 bits), and
// 64 MiB for the header and a PNG's other chunks.
std::uint64_t byteLimit(std::uint64_t max_cells) {
  constexpr std::uint64_t kSlack = std::uint64_t(1) << 26;
  constexpr std::uint64_t kMax = ~std::uint64_t(0);
  return max_cells >= (kMax - kSlack) / 8 ? kMax : max_cells * 8 + kSlack;
}

}  // namespace

GridImage decodeGridImage(const std::string& bytes, const std::string& name,
                          const InputField& field, std::uint64_t max_cells) {
  if (imageKind(bytes, name, field) == ImageKind::kPng)
    return decodePng(bytes, name, field, max_cells);
  return PgmReader(bytes, name, field).read(max_cells);
}

GridImage readGridImage(const std::string& path, const InputField& field, std::uint64_t max_cells) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) throw InputError(field, "'" + path + "' is a folder, not a file");
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw InputError(field, "'" + path + "' is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(field, "cannot read file '" + path + "'");
  std::string bytes(kPngSignature.size(), '\0');
  in.read(&bytes[0], static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  imageKind(bytes, path, field);  // a file of another kind is not read further
  // The rest straight into the string (a stringstream copies it twice, slowly): in one read of
  // the file's size, then in growing blocks should it be longer.
  in.clear();
  std::size_t used = bytes.size();
  const std::uintmax_t size = fs::file_size(path, ec);
  const std::uint64_t limit = byteLimit(max_cells);
  const auto too_long = [&](std::uint64_t bytes_found) {
    return InputError(field, fmt::format("'{}' has {} bytes, more than an image of at most {} "
                                         "cells needs (GridLoadLimits::max_cells)",
                                         path, bytes_found, max_cells));
  };
  if (!ec && size > limit) throw too_long(size);
  for (std::size_t block = !ec && size > used ? std::size_t(size - used) + 1 : 1 << 16; in;) {
    bytes.resize(used + block);
    in.read(&bytes[used], static_cast<std::streamsize>(block));
    used += static_cast<std::size_t>(in.gcount());
    if (used > limit) throw too_long(used);
    block = std::min<std::size_t>(2 * block, std::size_t(1) << 26);
  }
  if (in.bad()) throw InputError(field, "cannot read file '" + path + "'");
  bytes.resize(used);
  return decodeGridImage(bytes, path, field, max_cells);
}

}  // namespace omniplan::grid_io
