// lightshafts: Wavefront OBJ meshes of scene.objects (docs/scene-format.md, "objects"), read with
// Debian's tinyobjloader (double precision). Only the faces' positions are used: polygons are
// triangulated by tinyobjloader; normals, texture coordinates, groups and materials are ignored
// (mtllib lines are not followed). Every problem is one SceneError naming the key and the file.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <string_view>
#include <string>
#include <vector>

#include <tiny_obj_loader.h>

#include "scene_json.h"

namespace lightshafts::scene_json {

namespace {

std::string readMeshText(const std::string& file, const std::string& path) {
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (!f) fail(path, "cannot read mesh file \"" + file + "\": " + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const size_t n = std::fread(buf, 1, sizeof buf, f);
    text.append(buf, n);
    if (text.size() > limits().maxMeshFileBytes) {
      std::fclose(f);
      fail(path, "cannot read mesh file \"" + file + "\": larger than " + formatBytes(double(limits().maxMeshFileBytes)));
    }
    if (n < sizeof buf) break;
  }
  const bool failed = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (failed) fail(path, "cannot read mesh file \"" + file + "\": " + std::strerror(err));
  return text;
}

// tinyobjloader's messages are multi-line; keep the first line.
std::string firstLine(const std::string& s) {
  const size_t end = s.find_first_of("\r\n");
  return sanitize(end == std::string::npos ? s : s.substr(0, end), true);
}

// What tinyobjloader accepts silently and we refuse: a vertex with fewer than three coordinates or a
// coordinate that is not a finite number (it reads "nan" as 0), a face with fewer than three
// vertices (it drops it with a warning). Also counts the faces' triangles, so that a file over the
// limit is refused before it is parsed (tinyobjloader's memory grows with it). Lines end at \n or
// \r; nothing is copied.
size_t checkObjLines(const std::string& text, const std::string& file, const std::string& path) {
  size_t lineNo = 0, triangles = 0, faces = 0;
  auto space = [](char c) { return c == ' ' || c == '\t'; };
  for (size_t pos = 0; pos < text.size();) {
    size_t end = pos;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
    ++lineNo;
    const std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    if (end < text.size() && text[end] == '\r' && pos < text.size() && text[pos] == '\n') ++pos;
    size_t i = 0;
    while (i < line.size() && space(line[i])) ++i;
    if (i + 1 >= line.size() || (line[i] != 'v' && line[i] != 'f') || !space(line[i + 1])) continue;
    const bool face = line[i] == 'f';
    auto where = [&] { return "mesh file \"" + file + "\", line " + std::to_string(lineNo) + ": "; };
    size_t tokens = 0;
    for (i += 1;;) {
      while (i < line.size() && space(line[i])) ++i;
      if (i >= line.size() || line[i] == '#') break;
      size_t j = i;
      while (j < line.size() && !space(line[j])) ++j;
      if (!face && tokens < 3) {
        char buf[64] = {};
        const std::string_view tok = line.substr(i, j - i);
        std::memcpy(buf, tok.data(), std::min(tok.size(), sizeof buf - 1));
        char* stop = nullptr;
        const double x = std::strtod(buf, &stop);
        if (tok.size() >= sizeof buf || stop == buf || *stop != '\0' || !std::isfinite(x))
          fail(path, where() + "vertex coordinate " + quote(std::string(tok)) + " is not a finite number");
      }
      ++tokens;
      i = j;
    }
    if (face) {
      if (tokens < 3) fail(path, where() + "a face needs at least 3 vertices, got " + std::to_string(tokens));
      ++faces;
      triangles += tokens - 2;
      if (triangles > limits().maxMeshTriangles)
        fail(path, "mesh file \"" + file + "\": more than " + std::to_string(limits().maxMeshTriangles) + " triangles");
    } else if (tokens < 3) {
      fail(path, where() + "a vertex needs 3 coordinates, got " + std::to_string(tokens));
    }
  }
  return faces;
}

}  // namespace

std::string resolveMeshPath(const std::string& file, const std::string& baseDirectory) {
  namespace fs = std::filesystem;
  fs::path p(file);
  if (p.is_relative() && !baseDirectory.empty()) p = fs::path(baseDirectory) / p;
  std::error_code ec;
  const fs::path abs = fs::absolute(p, ec);
  return (ec ? p : abs).lexically_normal().string();
}

std::vector<std::array<Vec3, 3>> readObjMesh(const std::string& file, double scale, const Vec3& translate,
                                              const std::string& path) {
  const std::string text = readMeshText(file, path);
  const size_t faceLines = checkObjLines(text, file, path);
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(text, "", config)) {
    const std::string why = firstLine(reader.Error());
    fail(path, "cannot read mesh file \"" + file + "\": " + (why.empty() ? "not a Wavefront OBJ file" : why));
  }
  const std::vector<tinyobj::real_t>& v = reader.GetAttrib().vertices;
  const size_t vertices = v.size() / 3;
  std::vector<std::array<Vec3, 3>> triangles;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const tinyobj::mesh_t& m = shape.mesh;
    size_t first = 0;
    for (size_t face = 0; face < m.num_face_vertices.size(); ++face) {
      const size_t n = m.num_face_vertices[face];
      if (n != 3) fail(path, "mesh file \"" + file + "\": face " + std::to_string(face + 1) + " has " + std::to_string(n) + " vertices after triangulation");
      std::array<Vec3, 3> tri{};
      for (size_t k = 0; k < 3; ++k) {
        const int idx = m.indices[first + k].vertex_index;
        if (idx < 0 || size_t(idx) >= vertices)
          fail(path, "mesh file \"" + file + "\": face " + std::to_string(face + 1) + " refers to vertex " + std::to_string(idx + 1) +
                         " of " + std::to_string(vertices));
        for (int a = 0; a < 3; ++a) {
          const double x = double(v[3 * size_t(idx) + a]);
          if (!std::isfinite(x))
            fail(path, "mesh file \"" + file + "\": vertex " + std::to_string(idx + 1) + " is not finite (" + fmt(x) + ")");
          tri[k][a] = x * scale + translate[a];
        }
      }
      triangles.push_back(tri);
      if (triangles.size() > limits().maxMeshTriangles)
        fail(path, "mesh file \"" + file + "\": more than " + std::to_string(limits().maxMeshTriangles) + " triangles");
      first += n;
    }
  }
  if (triangles.empty())
    fail(path, "mesh file \"" + file + "\" has no faces" +
                   (faceLines ? " (tinyobjloader triangulated none of its " + std::to_string(faceLines) + " face lines)" : std::string()));
  return triangles;
}

}  // namespace lightshafts::scene_json
