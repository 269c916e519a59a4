#include "server/data_root.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "gridlight/error.h"

namespace gridlight::server {
namespace fs = std::filesystem;

namespace {

// `inner` equals `root` or lies below it, compared component by component.
bool is_within(const fs::path& root, const fs::path& inner) {
  auto r = root.begin(), i = inner.begin();
  for (; r != root.end(); ++r, ++i) {
    if (r->empty()) continue;  // a trailing separator
    if (i == inner.end() || *r != *i) return false;
  }
  return true;
}

}  // namespace

DataRoot::DataRoot(const std::string& dir) {
  std::error_code ec;
  const fs::path p = fs::canonical(dir.empty() ? "." : dir, ec);
  if (ec || !fs::is_directory(p, ec)) throw InputError(dir + ": --data-root is not a folder");
  root_ = p.string();
}

bool DataRoot::contains(const std::string& absolute) const {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(absolute, ec);
  return !ec && is_within(fs::path(root_), p);
}

std::string DataRoot::resolve(const std::string& relative, bool must_exist) const {
  const std::string shown = "'" + relative + "'";
  if (relative.find('\0') != std::string::npos) throw InputError("path " + shown + " holds a NUL character");
  const fs::path rel(relative);
  if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory())
    throw InputError("path " + shown + " is absolute: give it relative to the data root");
  for (const fs::path& part : rel)
    if (part == "..") throw InputError("path " + shown + " leaves the data root ('..')");
  std::error_code ec;
  const fs::path joined = fs::path(root_) / rel;
  const fs::path real = fs::weakly_canonical(joined, ec);
  if (ec) throw InputError("path " + shown + ": " + ec.message());
  if (!is_within(fs::path(root_), real)) throw InputError("path " + shown + " leads outside the data root");
  if (must_exist && !fs::exists(real, ec)) throw InputError("path " + shown + " does not exist in the data root");
  if (!must_exist) {
    // The folder it goes in must exist inside the root, and the name itself
    // must not be a symlink (weakly_canonical resolved what exists).
    if (!fs::is_directory(real.parent_path(), ec)) throw InputError("path " + shown + ": its folder does not exist");
    if (fs::is_symlink(joined, ec)) throw InputError("path " + shown + " is a symlink; refusing to write through it");
  }
  return real.string();
}

std::string DataRoot::relative(const std::string& absolute) const {
  std::string rel = fs::path(absolute).lexically_relative(root_).generic_string();
  return rel.empty() ? "." : rel;
}

std::vector<DirEntry> DataRoot::list(const std::string& relative) const {
  const std::string dir = resolve(relative);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError("path '" + relative + "' is not a folder");
  std::vector<DirEntry> out;
  fs::directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  if (ec) throw InputError("path '" + relative + "': cannot list (" + ec.message() + ")");
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    const fs::path p = it->path();
    const fs::path real = fs::weakly_canonical(p, ec);
    if (ec || !is_within(fs::path(root_), real)) {
      ec.clear();
      continue;
    }
    DirEntry e;
    e.name = p.filename().string();
    e.is_dir = fs::is_directory(real, ec);
    if (!e.is_dir) {
      if (!fs::is_regular_file(real, ec)) continue;
      e.size = uint64_t(fs::file_size(real, ec));
    }
    ec.clear();
    out.push_back(std::move(e));
  }
  std::sort(out.begin(), out.end(), [](const DirEntry& a, const DirEntry& b) {
    if (a.is_dir != b.is_dir) return a.is_dir;
    return a.name < b.name;
  });
  return out;
}

}  // namespace gridlight::server
