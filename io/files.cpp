#include "io/files.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "gridlight/error.h"
#include "gridlight/output.h"

namespace gridlight {
namespace {
namespace fs = std::filesystem;

void remove_quietly(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

}  // namespace

std::string read_file_bytes(const std::string& path, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path + ": cannot open file (" + std::strerror(errno) + ")");
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path + ": cannot read file size");
  std::string bytes(std::min(size_t(size), max_bytes), '\0');
  in.seekg(0);
  if (!bytes.empty() && !in.read(&bytes[0], std::streamsize(bytes.size()))) throw InputError(path + ": cannot read file");
  return bytes;
}

MappedFile::MappedFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot open file (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    void* m = ::mmap(nullptr, size_t(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (m != MAP_FAILED) {
      map_ = m;
      data_ = static_cast<const char*>(m);
      size_ = size_t(st.st_size);
      ::madvise(m, size_, MADV_SEQUENTIAL);
    }
  }
  ::close(fd);
  if (!map_) {  // empty, not a regular file, or not mappable: read it
    copy_ = read_file_bytes(path);
    data_ = copy_.data();
    size_ = copy_.size();
  }
}

MappedFile::~MappedFile() {
  if (map_) ::munmap(map_, size_);
}

void write_file_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
  // The temporary lives beside the target so that the rename never crosses
  // file systems; the target's directory must exist.
  std::error_code ec;
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw InputError(path + ": cannot write: directory '" + parent.string() + "' does not exist");
  if (fs::is_directory(path, ec)) throw InputError(path + ": cannot write: it is a directory");
  // A device, pipe or socket cannot take a rename (and /dev/full would
  // only fail later): gridlight writes regular files.
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec))
    throw InputError(path + ": cannot write: it is not a regular file (a device, pipe or socket); give a file path");
  const std::string tmp = path + ".tmp-" + std::to_string(getpid());
  try {
    write(tmp);
  } catch (...) {
    remove_quietly(tmp);
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    remove_quietly(tmp);
    throw InputError(path + ": cannot write: renaming the temporary file failed (" + std::strerror(err) + ")");
  }
}

void write_text_file(const std::string& path, const std::string& text) {
  write_file_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
  });
}

void write_render_outputs(const RenderOutputs& files, const Image& image, const std::string& stats_text) {
  Image im = image;
  if (!files.aux) {
    im.z.clear();
    im.n.clear();
  }
  std::vector<std::string> done;
  try {
    if (!files.exr.empty()) {
      write_exr(files.exr, im);
      done.push_back(files.exr);
    }
    if (!files.png.empty()) {
      write_png(files.png, im, files.background);
      done.push_back(files.png);
    }
    if (!files.stats_json.empty()) write_text_file(files.stats_json, stats_text);
  } catch (...) {
    for (auto& f : done) remove_quietly(f);
    throw;
  }
}

}  // namespace gridlight
