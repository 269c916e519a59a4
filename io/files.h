#pragma once
// Reading whole files, and writing them atomically: every file gridlight
// writes goes to a temporary name beside the target and is renamed over it,
// so a failed write leaves nothing behind.
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace gridlight {

// The file's bytes, at most max_bytes of them from its start. Throws
// InputError "<path>: cannot open file (<reason>)" and the like.
std::string read_file_bytes(const std::string& path, size_t max_bytes = std::string::npos);

// A whole file's bytes, mapped read-only into memory (or, where it cannot be
// mapped, read), for large inputs read in one sequential pass. Throws like
// read_file_bytes.
class MappedFile {
 public:
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view bytes() const { return {data_, size_}; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
  void* map_ = nullptr;
  std::string copy_;  // when the file could not be mapped
};

// Calls write(tmp) to fill a temporary file beside `path`, then renames it to
// `path`. When write throws or the rename fails, the temporary is removed.
// Throws InputError naming `path` (e.g. when its directory does not exist).
void write_file_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& write);

}  // namespace gridlight
