#pragma once
// The reader registry: which reader reads a scene's data entry, chosen by the
// entry's content or its data.format, and one entry point per reader that
// takes its files' bytes from anywhere (disk, an upload, a fuzzer).
#include <functional>
#include <string>
#include <vector>

#include "gridlight/dataset.h"
#include "io/mesh.h"

namespace gridlight {

// The bytes of a named file, at most max_bytes from its start (npos: all);
// throws InputError naming it when it cannot.
using FileBytes = std::function<std::string(const std::string& path, size_t max_bytes)>;
// Reads from disk.
FileBytes disk_files();

struct ReadResult {
  std::vector<DataBlock> blocks;
  std::string scalar_name;  // the scalar chosen (the entry's or the reader's default)
  std::vector<std::string> scalar_names;  // every scalar the entry offers, in the order `info` lists them
  std::vector<std::string> warnings;
};

struct Reader {
  std::string name;         // the data.format token that selects it, e.g. "plot3d"
  std::string description;  // for messages and docs
  // Whether the reader recognises a file by its path and first bytes (up to 256).
  std::function<bool(const std::string& path, const std::string& head)> claims;
  // `key` names the entry in messages (data, data.1); `format` holds the
  // data.format tokens left after the reader's own name was removed.
  std::function<ReadResult(const DataSource& entry, const std::string& key, const std::string& format,
                           const FileBytes& files)>
      read;
};

// Every registered reader, in the order they are asked to claim a file; the
// last (Plot3D, whose files carry no signature) claims what no other does.
const std::vector<Reader>& readers();

// The reader for an entry: the one its data.format names, else the first that
// claims its grid file. Throws InputError naming key.format or the file, also
// for files in a known format that no reader of this version reads.
const Reader& choose_reader(const DataSource& entry, const std::string& key, const FileBytes& files,
                            std::string* remaining_format);

// The mesh file behind an entry read by a mesh reader (vtk, vtu, cgns), with
// all its arrays (for `info`); *reader gets the reader's name. Returns false,
// reading nothing, for the other readers (Plot3D, the demo).
bool read_mesh_entry(const DataSource& entry, const std::string& key, const FileBytes& files, MeshFile* file,
                     std::string* reader);

// choose_reader, then read.
ReadResult read_data_entry(const DataSource& entry, const std::string& key, const FileBytes& files = disk_files());

}  // namespace gridlight
