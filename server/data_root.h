#pragma once
// The folder a server may read from and write to (`--data-root`): every path a
// client names is resolved here, symlinks followed, and refused unless it ends
// up inside the root. Nothing outside it is ever opened or listed.
#include <cstdint>
#include <string>
#include <vector>

namespace gridlight::server {

struct DirEntry {
  std::string name;
  bool is_dir = false;
  uint64_t size = 0;
};

class DataRoot {
 public:
  // Throws InputError when `dir` is not an existing directory.
  explicit DataRoot(const std::string& dir);
  const std::string& path() const { return root_; }  // absolute, symlinks resolved

  // The absolute path of `relative` (a path relative to the root, '/'
  // separated; "" or "." is the root itself) when it lies inside the root
  // after resolving symlinks; InputError naming `relative` otherwise. With
  // must_exist false, the last component may be missing (a file to write).
  std::string resolve(const std::string& relative, bool must_exist = true) const;
  // Whether an absolute path lies inside the root once symlinks are resolved.
  bool contains(const std::string& absolute) const;
  // `absolute` (inside the root) relative to the root, '/' separated.
  std::string relative(const std::string& absolute) const;

  // The entries of a folder inside the root, folders first, then by name;
  // entries whose target lies outside the root (symlinks) are left out.
  std::vector<DirEntry> list(const std::string& relative) const;

 private:
  std::string root_;
};

}  // namespace gridlight::server
