#include "gridlight/image.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <unistd.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfOutputFile.h>
#include <png.h>

#include "gridlight/error.h"
#include "io/files.h"

namespace gridlight {
namespace {

namespace fs = std::filesystem;

// Larger images than this are refused on read (a damaged header would
// otherwise ask for an absurd allocation); the scene allows at most 2^28.
constexpr int64_t kMaxPixels = int64_t(1) << 28;

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw InputError(path + ": " + problem);
}

void check_image(const std::string& path, const Image& im) {
  if (im.width < 1 || im.height < 1 || int64_t(im.width) * im.height > kMaxPixels)
    fail(path, "cannot write: image size " + std::to_string(im.width) + " x " + std::to_string(im.height) +
                   " is empty or too large");
  const size_t pixels = size_t(im.width) * size_t(im.height);
  if (im.rgba.size() != 4 * pixels)
    fail(path, "cannot write: image holds " + std::to_string(im.rgba.size()) + " RGBA values, expected 4 x " +
                   std::to_string(pixels));
  if (!im.z.empty() && im.z.size() != pixels)
    fail(path, "cannot write: Z holds " + std::to_string(im.z.size()) + " values, expected " + std::to_string(pixels));
  if (!im.n.empty() && im.n.size() != pixels)
    fail(path, "cannot write: N holds " + std::to_string(im.n.size()) + " values, expected " + std::to_string(pixels));
}

// ---------------------------------------------------------------------------
// libpng reports errors by longjmp; the functions below keep every C++
// object with a destructor outside the frame that calls setjmp.

struct PngError {
  char message[256] = "unknown libpng error";
};

void png_error_handler(png_structp png, png_const_charp message) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", message);
  png_longjmp(png, 1);
}

void png_warning_handler(png_structp, png_const_charp) {}

// PNG settings: zlib level 1 and the Sub filter on every row.
// A 512 x 512 frame encodes in a few milliseconds at a ratio close to the
// default level's (bench/results/serve-vm.md).
constexpr int kPngZlibLevel = 1;

struct PngSink {
  std::vector<unsigned char>* bytes;
  bool out_of_memory = false;
};

void png_append(png_structp png, png_bytep data, png_size_t length) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  try {
    sink->bytes->insert(sink->bytes->end(), data, data + length);
  } catch (...) {
    sink->out_of_memory = true;
    png_error(png, "out of memory");
  }
}

void png_flush_nothing(png_structp) {}

bool png_encode_rows(PngSink* sink, int width, int height, const unsigned char* rgb, PngError* err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, png_error_handler, png_warning_handler);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, sink, png_append, png_flush_nothing);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, kPngZlibLevel);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, rgb + size_t(y) * size_t(width) * 3);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

// OpenEXR output into memory.
class MemoryOStream : public Imf::OStream {
 public:
  MemoryOStream() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    if (pos_ + size_t(n) > bytes_.size()) bytes_.resize(pos_ + size_t(n));
    std::memcpy(bytes_.data() + pos_, c, size_t(n));
    pos_ += size_t(n);
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = size_t(pos); }
  std::vector<unsigned char>& bytes() { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
  size_t pos_ = 0;
};

// OpenEXR input from memory.
class MemoryIStream : public Imf::IStream {
 public:
  MemoryIStream(const std::string& bytes, const std::string& name) : Imf::IStream(name.c_str()), bytes_(bytes) {}
  bool read(char c[], int n) override {
    if (n < 0 || size_t(n) > bytes_.size() - pos_) throw std::runtime_error("file ends early (truncated)");
    std::memcpy(c, bytes_.data() + pos_, size_t(n));
    pos_ += size_t(n);
    return pos_ < bytes_.size();
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override {
    if (pos > bytes_.size()) throw std::runtime_error("seek past the end (truncated)");
    pos_ = size_t(pos);
  }

 private:
  const std::string& bytes_;
  size_t pos_ = 0;
};

void write_bytes(const std::string& path, const std::vector<unsigned char>& bytes, const char* what) {
  write_file_atomically(path, [&](const std::string& tmp) {
    FILE* fp = std::fopen(tmp.c_str(), "wb");
    if (!fp) fail(path, std::string("cannot write: ") + std::strerror(errno));
    bool ok = std::fwrite(bytes.data(), 1, bytes.size(), fp) == bytes.size();
    ok = std::fflush(fp) == 0 && ok;
    const int saved = errno;
    ok = std::fclose(fp) == 0 && ok;
    if (!ok) fail(path, std::string("cannot write ") + what + ": " + std::strerror(errno ? errno : saved));
  });
}

struct PngRead {
  PngError err;
  const unsigned char* data = nullptr;  // the file's bytes
  size_t size = 0, pos = 0;
  png_uint_32 width = 0, height = 0;
  std::vector<unsigned char>* rgb = nullptr;    // owned by the caller
  std::vector<png_bytep>* rows = nullptr;       // owned by the caller
};

void png_take(png_structp png, png_bytep out, png_size_t length) {
  auto* r = static_cast<PngRead*>(png_get_io_ptr(png));
  if (length > r->size - r->pos) png_error(png, "file ends early (truncated)");
  std::memcpy(out, r->data + r->pos, length);
  r->pos += length;
}

bool png_read_rows(PngRead* r) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r->err, png_error_handler, png_warning_handler);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, r, png_take);
  png_set_sig_bytes(png, 8);
  r->pos = 8;
  png_read_info(png, info);
  r->width = png_get_image_width(png, info);
  r->height = png_get_image_height(png, info);
  if (r->width == 0 || r->height == 0 || int64_t(r->width) * r->height > kMaxPixels) {
    std::snprintf(r->err.message, sizeof r->err.message, "image size %ux%u is empty or too large",
                  unsigned(r->width), unsigned(r->height));
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  // Deflate expands at most about 1032:1: a header asking for more pixels
  // than the file can hold is damage, refused before anything is allocated.
  if (double(r->width) * double(r->height) > 1100.0 * double(r->size)) {
    std::snprintf(r->err.message, sizeof r->err.message,
                  "image size %ux%u cannot fit in a file of %zu bytes (truncated or corrupt)", unsigned(r->width),
                  unsigned(r->height), r->size);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  // Whatever the file holds, hand back 8-bit RGB (values unchanged: no gamma).
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != size_t(r->width) * 3) {
    std::snprintf(r->err.message, sizeof r->err.message, "unsupported PNG pixel layout");
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  r->rgb->assign(size_t(r->width) * r->height * 3, 0);
  r->rows->resize(r->height);
  for (png_uint_32 y = 0; y < r->height; ++y) (*r->rows)[y] = r->rgb->data() + size_t(y) * r->width * 3;
  png_read_image(png, r->rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------

std::vector<unsigned char> encode_exr(const Image& im) {
  check_image("OpenEXR", im);
  const int w = im.width, h = im.height;
  MemoryOStream stream;
  try {
    Imf::Header header(w, h);
    Imf::FrameBuffer fb;
    char* rgba = reinterpret_cast<char*>(const_cast<float*>(im.rgba.data()));
    const char* names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c) {
      header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, rgba + c * sizeof(float), 4 * sizeof(float),
                                     size_t(w) * 4 * sizeof(float)));
    }
    auto extra = [&](const char* name, const std::vector<float>& v) {
      if (v.empty()) return;
      header.channels().insert(name, Imf::Channel(Imf::FLOAT));
      fb.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(v.data())), sizeof(float),
                                 size_t(w) * sizeof(float)));
    };
    extra("Z", im.z);
    extra("N", im.n);
    Imf::OutputFile file(stream, header);
    file.setFrameBuffer(fb);
    file.writePixels(h);
  } catch (const std::exception& e) {
    throw InputError(std::string("cannot encode OpenEXR: ") + e.what());
  }
  return std::move(stream.bytes());
}

void write_exr(const std::string& path, const Image& im) {
  check_image(path, im);
  std::vector<unsigned char> bytes;
  try {
    bytes = encode_exr(im);
  } catch (const InputError& e) {
    fail(path, e.what());
  }
  write_bytes(path, bytes, "OpenEXR");
}

Image read_exr(const std::string& path) { return decode_exr(read_file_bytes(path, size_t(1) << 31), path); }

Image decode_exr(const std::string& bytes, const std::string& path) {
  Image im;
  try {
    MemoryIStream stream(bytes, path);
    Imf::InputFile file(stream);
    const Imath::Box2i dw = file.header().dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    if (w < 1 || h < 1 || w * h > kMaxPixels)
      fail(path, "OpenEXR data window " + std::to_string(w) + " x " + std::to_string(h) + " is empty or too large");
    im.width = int(w), im.height = int(h);
    const Imf::ChannelList& channels = file.header().channels();
    for (const char* c : {"R", "G", "B"})
      if (!channels.findChannel(c)) fail(path, std::string("OpenEXR file has no channel ") + c);
    const size_t pixels = size_t(w) * size_t(h);
    im.rgba.assign(4 * pixels, 0.0f);
    Imf::FrameBuffer fb;
    const char* names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c)
      fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, im.rgba.data() + c, dw, 4 * sizeof(float),
                                           size_t(w) * 4 * sizeof(float), 1, 1, c == 3 ? 1.0 : 0.0));
    auto extra = [&](const char* name, std::vector<float>& v) {
      if (!channels.findChannel(name)) return;
      v.assign(pixels, 0.0f);
      fb.insert(name, Imf::Slice::Make(Imf::FLOAT, v.data(), dw, sizeof(float), size_t(w) * sizeof(float)));
    };
    extra("Z", im.z);
    extra("N", im.n);
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    fail(path, std::string("cannot read OpenEXR: ") + e.what());
  }
  return im;
}

std::vector<unsigned char> png_bytes_rgb(const Image& im, const std::array<double, 3>& background) {
  const size_t pixels = size_t(std::max(im.width, 0)) * size_t(std::max(im.height, 0));
  if (im.rgba.size() != 4 * pixels)
    throw InputError("PNG: image holds " + std::to_string(im.rgba.size()) + " RGBA values, expected 4 x " +
                     std::to_string(pixels));
  std::vector<unsigned char> out(3 * pixels);
  for (size_t p = 0; p < pixels; ++p) {
    const double t = 1.0 - double(im.rgba[4 * p + 3]);
    for (int c = 0; c < 3; ++c) {
      double v = double(im.rgba[4 * p + c]) + t * background[c];
      v = v > 0 ? (v < 1 ? v : 1) : 0;  // NaN becomes 0
      out[3 * p + c] = static_cast<unsigned char>(std::floor(v * 255 + 0.5));
    }
  }
  return out;
}

std::vector<unsigned char> encode_png(const Image& im, const std::array<double, 3>& background) {
  if (im.width < 1 || im.height < 1) throw InputError("PNG: cannot encode: image is empty");
  const std::vector<unsigned char> rgb = png_bytes_rgb(im, background);
  std::vector<unsigned char> bytes;
  bytes.reserve(rgb.size() / 2);
  PngSink sink{&bytes};
  PngError err;
  if (!png_encode_rows(&sink, im.width, im.height, rgb.data(), &err)) {
    if (sink.out_of_memory) throw std::bad_alloc();
    throw InputError(std::string("cannot encode PNG: ") + err.message);
  }
  return bytes;
}

void write_png(const std::string& path, const Image& im, const std::array<double, 3>& background) {
  if (im.width < 1 || im.height < 1) fail(path, "cannot write: image is empty");
  std::vector<unsigned char> bytes;
  try {
    bytes = encode_png(im, background);
  } catch (const InputError& e) {
    fail(path, e.what());
  }
  write_bytes(path, bytes, "PNG");
}

std::vector<unsigned char> decode_png_rgb(const std::string& bytes, const std::string& path, int* width,
                                          int* height) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 8 || png_sig_cmp(data, 0, 8) != 0) fail(path, "not a PNG file");
  std::vector<unsigned char> rgb;
  std::vector<png_bytep> rows;
  PngRead r;
  r.data = data;
  r.size = bytes.size();
  r.rgb = &rgb;
  r.rows = &rows;
  if (!png_read_rows(&r)) fail(path, std::string("cannot read PNG: ") + r.err.message);
  if (width) *width = int(r.width);
  if (height) *height = int(r.height);
  return rgb;
}

std::vector<unsigned char> read_png_rgb(const std::string& path, int* width, int* height) {
  return decode_png_rgb(read_file_bytes(path, size_t(1) << 31), path, width, height);
}

}  // namespace gridlight
