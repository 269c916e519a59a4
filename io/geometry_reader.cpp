#include "io/geometry_reader.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "gridlight/error.h"
#include "io/files.h"

namespace gridlight {
namespace {

std::string lower_extension(const std::string& name) {
  const size_t dot = name.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : name.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// OBJ vertices checked for finite coordinates and face indices against the
// vertices before them (1-based, or negative: relative to the last vertex
// read), so that an error names the line; assimp's own messages do not, and
// it reads "nan" as a number.
void check_obj_indices(const std::string& bytes, const std::string& name) {
  std::istringstream in(bytes);
  std::string line;
  int64_t vertices = 0, lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream words(line);
    std::string tag;
    if (!(words >> tag)) continue;
    if (tag == "v") {
      ++vertices;
      for (int c = 0; c < 3; ++c) {
        std::string word;
        char* end = nullptr;
        const double value = (words >> word) ? std::strtod(word.c_str(), &end) : 0.0;
        if (word.empty() || *end != '\0' || !std::isfinite(value))
          throw InputError(name + ": line " + std::to_string(lineno) + ": vertex " + std::to_string(vertices) +
                           ": coordinate '" + word + "' is not a finite number");
      }
    } else if (tag == "f" || tag == "l" || tag == "p") {
      std::string corner;
      while (words >> corner) {
        const long long i = std::strtoll(corner.c_str(), nullptr, 10);  // the vertex index before any '/'
        const long long resolved = i < 0 ? vertices + i + 1 : i;
        if (i == 0 || resolved < 1 || resolved > vertices)
          throw InputError(name + ": line " + std::to_string(lineno) + ": face index " + std::to_string(i) +
                           " is out of range (" + std::to_string(vertices) + " vertices so far)");
      }
    }
  }
}

// A PLY header checked line by line before assimp sees the file: assimp
// 5.2 loops forever on some malformed headers (found by
// tests/fuzz/fuzz_geometry), and allocates what an element count claims.
// The header is "ply", "format ...", then element, property, comment and
// obj_info lines up to "end_header"; each element's count must fit in the
// bytes after the header (at least one byte per property of each row).
void check_ply_header(const std::string& bytes, const std::string& name) {
  if (bytes.compare(0, 3, "ply") != 0) throw InputError(name + ": not a PLY file (it does not start with 'ply')");
  // The end_header line: the word alone on its line.
  size_t end = std::string::npos;
  for (size_t at = bytes.find("\nend_header"); at != std::string::npos && at < (size_t(1) << 20);
       at = bytes.find("\nend_header", at + 1)) {
    const size_t after = at + 11;
    if (after == bytes.size() || bytes[after] == '\n' || (bytes[after] == '\r' && after + 1 < bytes.size() &&
                                                            bytes[after + 1] == '\n')) {
      end = at + 1;
      break;
    }
  }
  if (end == std::string::npos) throw InputError(name + ": PLY header has no end_header line in its first MiB");
  static const char* const kTypes[] = {"char",  "uchar", "short",  "ushort", "int",    "uint",    "float",  "double",
                                       "int8",  "uint8", "int16",  "uint16", "int32",  "uint32",  "float32", "float64"};
  auto is_type = [&](const std::string& t) {
    for (const char* k : kTypes)
      if (t == k) return true;
    return false;
  };
  std::istringstream in(bytes.substr(0, end));
  std::string line;
  int lineno = 0;
  bool format = false;
  uint64_t rows_bytes = 0;  // the least the elements need
  uint64_t count = 0, properties = 0;
  auto close_element = [&] {
    rows_bytes += count * std::max<uint64_t>(properties, 1);
    count = properties = 0;
  };
  auto bad = [&](const std::string& problem) {
    throw InputError(name + ": PLY header line " + std::to_string(lineno) + ": " + problem);
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string tag;
    words >> tag;
    if (lineno == 1) {
      if (tag != "ply") bad("expected 'ply'");
      continue;
    }
    if (tag.empty() || tag == "comment" || tag == "obj_info") continue;
    if (tag == "format") {
      std::string kind, version, extra;
      words >> kind >> version >> extra;
      if (kind != "ascii" && kind != "binary_little_endian" && kind != "binary_big_endian")
        bad("unknown format '" + kind + "'");
      if (version != "1.0" || !extra.empty()) bad("expected 'format " + kind + " 1.0'");
      format = true;
    } else if (tag == "element") {
      close_element();
      std::string element, n;
      words >> element >> n;
      char* stop = nullptr;
      const unsigned long long v = std::strtoull(n.c_str(), &stop, 10);
      if (element.empty() || n.empty() || *stop != '\0' || n[0] == '-') bad("expected 'element NAME COUNT'");
      count = v;
    } else if (tag == "property") {
      std::vector<std::string> w;
      for (std::string t; words >> t;) w.push_back(t);
      const bool ok = (w.size() == 2 && is_type(w[0])) ||
                      (w.size() == 4 && w[0] == "list" && is_type(w[1]) && is_type(w[2]));
      if (!ok) bad("expected 'property TYPE NAME' or 'property list COUNT_TYPE ITEM_TYPE NAME'");
      ++properties;
    } else {
      bad("unexpected '" + tag + "' before end_header");
    }
  }
  close_element();
  if (!format) throw InputError(name + ": PLY header has no format line");
  const uint64_t body = bytes.size() - end;
  if (rows_bytes > body)
    throw InputError(name + ": PLY header's elements need at least " + std::to_string(rows_bytes) +
                     " bytes, the file has " + std::to_string(body) + " after its header (truncated or damaged)");
}

}  // namespace

SurfaceMesh read_geometry_bytes(const std::string& bytes, const std::string& name, const GeometrySpec& spec) {
  const std::string ext = lower_extension(name);
  if (ext != "obj" && ext != "stl" && ext != "ply")
    throw InputError(name + ": geometry must be an OBJ, STL or PLY file (by its extension)");
  if (ext == "obj") check_obj_indices(bytes, name);
  if (ext == "ply") check_ply_header(bytes, name);
  Assimp::Importer importer;
  // No triangulation by assimp (gridlight splits polygons itself, SPEC 3);
  // identical vertices joined so that neighbouring triangles share nodes and
  // the surface stays watertight (STL files repeat every vertex).
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), aiProcess_JoinIdenticalVertices,
                                                     ext.c_str());
  if (!scene) throw InputError(name + ": cannot read geometry: " + importer.GetErrorString());
  SurfaceMesh out;
  out.color = spec.color;
  out.origin = name;
  // Placement: p' = R (S p) + T, R = Rz Ry Rx.
  const double d2r = M_PI / 180.0;
  const double cx = std::cos(spec.rotate[0] * d2r), sx = std::sin(spec.rotate[0] * d2r);
  const double cy = std::cos(spec.rotate[1] * d2r), sy = std::sin(spec.rotate[1] * d2r);
  const double cz = std::cos(spec.rotate[2] * d2r), sz = std::sin(spec.rotate[2] * d2r);
  const double R[3][3] = {{cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx},
                          {sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx},
                          {-sy, cy * sx, cy * cx}};
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const uint32_t base = uint32_t(out.x.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      const double s[3] = {p.x * spec.scale[0], p.y * spec.scale[1], p.z * spec.scale[2]};
      if (!std::isfinite(s[0]) || !std::isfinite(s[1]) || !std::isfinite(s[2]))
        throw InputError(name + ": vertex " + std::to_string(base + v) + " has a non-finite coordinate");
      double q[3];
      for (int a = 0; a < 3; ++a) q[a] = R[a][0] * s[0] + R[a][1] * s[1] + R[a][2] * s[2] + spec.translate[size_t(a)];
      out.x.push_back(q[0]);
      out.y.push_back(q[1]);
      out.z.push_back(q[2]);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices < 3) continue;  // points and lines are no surface
      std::vector<uint32_t> v;
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices)
          throw InputError(name + ": face " + std::to_string(f) + ": index " + std::to_string(face.mIndices[k]) +
                           " is out of range");
        v.push_back(base + face.mIndices[k]);
      }
      std::rotate(v.begin(), std::min_element(v.begin(), v.end()), v.end());
      for (size_t k = 1; k + 1 < v.size(); ++k) out.triangles.insert(out.triangles.end(), {v[0], v[k], v[k + 1]});
    }
  }
  if (out.triangles.empty()) throw InputError(name + ": no triangle (the geometry file holds no polygon)");
  return out;
}

SurfaceMesh read_geometry(const GeometrySpec& spec) {
  return read_geometry_bytes(read_file_bytes(spec.file), spec.file, spec);
}

}  // namespace gridlight
