#pragma once
// What the fuzz targets share. Each target feeds one input surface with the
// fuzzer's bytes; bad input must end in InputError (a clear message), never
// in a crash, a sanitizer report, a hang or another exception: those escape
// and libFuzzer reports them.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gridlight::fuzz {

inline std::string bytes(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// The input cut at NUL bytes into at most `max_parts` parts (the last holds
// the rest).
inline std::vector<std::string> split_nul(const uint8_t* data, size_t size, size_t max_parts) {
  std::vector<std::string> parts(1);
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == 0 && parts.size() < max_parts) parts.emplace_back();
    else parts.back().push_back(char(data[i]));
  }
  return parts;
}

// A length-prefixed pair: [4-byte little-endian n][n bytes][the rest].
inline bool split_pair(const uint8_t* data, size_t size, std::string* first, std::string* second) {
  if (size < 4) return false;
  const size_t n = size_t(data[0]) | size_t(data[1]) << 8 | size_t(data[2]) << 16 | size_t(data[3]) << 24;
  if (n > size - 4) return false;
  *first = bytes(data + 4, n);
  *second = bytes(data + 4 + n, size - 4 - n);
  return true;
}

}  // namespace gridlight::fuzz
