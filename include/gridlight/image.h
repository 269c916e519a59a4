#pragma once
// Images (SPEC 6 output): OpenEXR (RGBA float32 premultiplied, optional Z and
// N) and PNG (composited over the background). Both write a temporary file in
// the target's directory and rename it, so a failed write leaves nothing.
#include <array>
#include <string>
#include <vector>

namespace gridlight {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;  // 4 per pixel, row 0 at the top, premultiplied (C, 1 - T)
  std::vector<float> z;     // empty, or one per pixel (infinite where nothing)
  std::vector<float> n;     // empty, or one per pixel (mean crossings with t > 0)
};

void write_exr(const std::string& path, const Image& image);
Image read_exr(const std::string& path);  // reads RGBA, and Z and N when present

// PNG value = C + T * background, clamped to [0,1], * 255, rounded half up.
std::vector<unsigned char> png_bytes_rgb(const Image& image, const std::array<double, 3>& background);
void write_png(const std::string& path, const Image& image, const std::array<double, 3>& background);
// The bytes write_exr and write_png write, in memory (for the server). Throw
// InputError on an empty or inconsistent image.
std::vector<unsigned char> encode_exr(const Image& image);
std::vector<unsigned char> encode_png(const Image& image, const std::array<double, 3>& background);
// Reads an 8-bit RGB or RGBA PNG; returns rgb bytes row-major, top row first.
std::vector<unsigned char> read_png_rgb(const std::string& path, int* width, int* height);
// The same two from a file's bytes in memory; `path` names it in messages.
Image decode_exr(const std::string& bytes, const std::string& path);
std::vector<unsigned char> decode_png_rgb(const std::string& bytes, const std::string& path, int* width, int* height);

}  // namespace gridlight
