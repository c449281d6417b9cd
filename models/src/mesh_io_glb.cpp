// glTF 2.0 binary: one primitive per part with a PBR material named after it.
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <sstream>

#include "little_endian.hpp"
#include "mesh_io_detail.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/mesh_io.hpp"

// Header-only use of tinygltf: geometry and materials only, so no image codec is compiled in or linked.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

namespace procspace {
namespace {

using namespace mesh_io;

int add_view(tinygltf::Model& model, std::string& bin, const std::string& data, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = bin.size();  // every payload is a multiple of 4 bytes, so views stay 4-aligned
  view.byteLength = data.size();
  view.target = target;
  bin += data;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& model, int view, int component, int type, size_t count) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.componentType = component;
  a.type = type;
  a.count = count;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size()) - 1;
}

// Elements of an accessor as floats (VEC3 FLOAT) or indices (SCALAR unsigned), bounds-checked.
class GlbAccessors {
 public:
  GlbAccessors(const tinygltf::Model& model, const std::string& path) : model_(model), path_(path) {}

  std::vector<Eigen::Vector3f> vec3(int index, const char* what) const {
    const tinygltf::Accessor& a = accessor(index, what);
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.type != TINYGLTF_TYPE_VEC3)
      throw FormatError(fmt::format("'{}': accessor {} ({}) must be FLOAT VEC3", path_, index, what));
    const auto [base, stride] = locate(a, index, what, 12);
    std::vector<Eigen::Vector3f> out(a.count);
    for (size_t i = 0; i < a.count; ++i)
      for (int k = 0; k < 3; ++k) out[i][k] = get_le<float>(base + i * stride + 4 * k);
    return out;
  }

  std::vector<uint32_t> indices(int index) const {
    const tinygltf::Accessor& a = accessor(index, "indices");
    size_t size = 0;
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) size = 4;
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) size = 2;
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) size = 1;
    if (size == 0 || a.type != TINYGLTF_TYPE_SCALAR)
      throw FormatError(fmt::format("'{}': accessor {} (indices) must be an unsigned SCALAR", path_, index));
    const auto [base, stride] = locate(a, index, "indices", size);
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) {
      const char* p = base + i * stride;
      out[i] = size == 4 ? get_le<uint32_t>(p) : size == 2 ? get_le<uint16_t>(p) : get_le<uint8_t>(p);
    }
    return out;
  }

 private:
  const tinygltf::Accessor& accessor(int index, const char* what) const {
    if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size())
      throw FormatError(fmt::format("'{}': {} accessor {} does not exist", path_, what, index));
    const tinygltf::Accessor& a = model_.accessors[index];
    if (a.sparse.isSparse)
      throw FormatError(fmt::format("'{}': accessor {} ({}) is sparse", path_, index, what));
    return a;
  }

  std::pair<const char*, size_t> locate(const tinygltf::Accessor& a, int index, const char* what,
                                        size_t element) const {
    if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= model_.bufferViews.size())
      throw FormatError(fmt::format("'{}': accessor {} ({}) has no valid bufferView", path_, index, what));
    const tinygltf::BufferView& v = model_.bufferViews[a.bufferView];
    if (v.buffer < 0 || static_cast<size_t>(v.buffer) >= model_.buffers.size())
      throw FormatError(fmt::format("'{}': bufferView {} has no valid buffer", path_, a.bufferView));
    const std::vector<unsigned char>& data = model_.buffers[v.buffer].data;
    const size_t stride = v.byteStride ? v.byteStride : element;
    if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
      throw FormatError(fmt::format("'{}': bufferView {} runs past its buffer", path_, a.bufferView));
    const bool fits = stride >= element && a.byteOffset <= v.byteLength &&
                      (a.count == 0 || ((a.count - 1) <= v.byteLength / stride &&
                                        a.byteOffset + (a.count - 1) * stride + element <= v.byteLength));
    if (!fits)
      throw FormatError(
          fmt::format("'{}': accessor {} ({}) runs past bufferView {}", path_, index, what, a.bufferView));
    return {reinterpret_cast<const char*>(data.data()) + v.byteOffset + a.byteOffset, stride};
  }

  const tinygltf::Model& model_;
  const std::string& path_;
};

}  // namespace

void write_glb(const Mesh& mesh, const std::string& path) {
  mesh.validate();
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "ProcSpace";
  std::string bin;
  tinygltf::Mesh gmesh;
  gmesh.name = "procspace";
  std::vector<int> local(mesh.vertex_count(), -1);
  for (Part part : parts_used(mesh)) {
    // One primitive per part, with only the vertices its triangles use.
    std::fill(local.begin(), local.end(), -1);
    std::string positions, normals, indices;
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
    size_t vertices = 0, corners = 0;
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      if (mesh.parts[t] != part) continue;
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.triangles[t][k];
        if (local[v] < 0) {
          local[v] = static_cast<int>(vertices++);
          const Eigen::Vector3f& p = mesh.positions[v];
          const Eigen::Vector3f n = mesh.normals[v].normalized();  // the validator wants unit length to ~1e-4
          for (int c = 0; c < 3; ++c) {
            put_le<float>(positions, p[c]);
            put_le<float>(normals, n[c]);
          }
          lo = lo.cwiseMin(p);
          hi = hi.cwiseMax(p);
        }
        put_le<uint32_t>(indices, static_cast<uint32_t>(local[v]));
        ++corners;
      }
    }
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    const int pos = add_accessor(model, add_view(model, bin, positions, TINYGLTF_TARGET_ARRAY_BUFFER),
                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, vertices);
    model.accessors[pos].minValues = {lo.x(), lo.y(), lo.z()};
    model.accessors[pos].maxValues = {hi.x(), hi.y(), hi.z()};
    prim.attributes["POSITION"] = pos;
    prim.attributes["NORMAL"] =
        add_accessor(model, add_view(model, bin, normals, TINYGLTF_TARGET_ARRAY_BUFFER),
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, vertices);
    prim.indices = add_accessor(model, add_view(model, bin, indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, corners);

    const Material& m = material(part);
    tinygltf::Material gm;
    gm.name = m.name;
    gm.doubleSided = true;
    gm.pbrMetallicRoughness.baseColorFactor = {m.color[0], m.color[1], m.color[2], 1.0};
    gm.pbrMetallicRoughness.metallicFactor = 0.0;
    gm.pbrMetallicRoughness.roughnessFactor = 0.8;
    model.materials.push_back(gm);
    prim.material = static_cast<int>(model.materials.size()) - 1;
    gmesh.primitives.push_back(prim);
  }

  tinygltf::Node node;
  node.name = "procspace";
  if (!gmesh.primitives.empty()) {
    tinygltf::Buffer buffer;
    buffer.data.assign(bin.begin(), bin.end());
    model.buffers.push_back(std::move(buffer));
    model.meshes.push_back(std::move(gmesh));
    node.mesh = 0;
  }
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ostringstream stream;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, stream, false, true) || !stream)
    throw IoError(fmt::format("cannot encode '{}' as glTF binary", path));
  write_file_atomically(path, stream.str());
}

Mesh read_glb(const std::string& path) {
  const std::string bytes = read_file(path);
  if (bytes.size() < 12 || bytes.compare(0, 4, "glTF") != 0)
    throw FormatError(fmt::format("'{}': not a glTF binary (no 'glTF' magic)", path));
  const uint32_t version = get_le<uint32_t>(bytes.data() + 4), length = get_le<uint32_t>(bytes.data() + 8);
  if (version != 2) throw FormatError(fmt::format("'{}': glTF binary version {} (need 2)", path, version));
  if (length != bytes.size())
    throw FormatError(fmt::format("'{}': header length {} but the file has {} bytes (truncated?)", path,
                                  length, bytes.size()));

  tinygltf::Model model;
  tinygltf::TinyGLTF gltf;
  std::string err, warn;
  if (!gltf.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                 static_cast<unsigned int>(bytes.size())))
    throw FormatError(fmt::format("'{}': invalid glTF: {}", path, err.empty() ? warn : err));

  const GlbAccessors accessors(model, path);
  Mesh mesh;
  for (size_t mi = 0; mi < model.meshes.size(); ++mi) {
    for (size_t pi = 0; pi < model.meshes[mi].primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = model.meshes[mi].primitives[pi];
      const std::string where = fmt::format("'{}' mesh {} primitive {}", path, mi, pi);
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1)
        throw FormatError(fmt::format("{}: mode {} is not TRIANGLES", where, prim.mode));
      if (prim.material < 0 || static_cast<size_t>(prim.material) >= model.materials.size())
        throw FormatError(fmt::format("{}: no material", where));
      const std::string& material_name = model.materials[prim.material].name;
      const auto part = part_from_name(material_name);
      if (!part)
        throw FormatError(fmt::format("{}: material '{}' is not a ProcSpace part", where, material_name));
      const auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) throw FormatError(fmt::format("{}: no POSITION attribute", where));
      Mesh piece;
      piece.positions = accessors.vec3(pos_it->second, "POSITION");
      const auto normal_it = prim.attributes.find("NORMAL");
      if (normal_it != prim.attributes.end()) {
        piece.normals = accessors.vec3(normal_it->second, "NORMAL");
        if (piece.normals.size() != piece.positions.size())
          throw FormatError(fmt::format("{}: {} normals for {} positions", where, piece.normals.size(),
                                        piece.positions.size()));
        for (size_t i = 0; i < piece.normals.size(); ++i) {
          const auto n = unit_normal(piece.normals[i]);
          if (!n) throw FormatError(fmt::format("{}: normal {} is zero or not finite", where, i));
          piece.normals[i] = *n;
        }
      }
      std::vector<uint32_t> idx;
      if (prim.indices >= 0) {
        idx = accessors.indices(prim.indices);
      } else {
        idx.resize(piece.positions.size());
        for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<uint32_t>(i);
      }
      if (idx.size() % 3 != 0)
        throw FormatError(fmt::format("{}: {} indices is not a multiple of 3", where, idx.size()));
      for (size_t i = 0; i < idx.size(); i += 3) {
        for (size_t k = 0; k < 3; ++k)
          if (idx[i + k] >= piece.positions.size())
            throw FormatError(
                fmt::format("{}: index {} outside [0, {})", where, idx[i + k], piece.positions.size()));
        piece.triangles.emplace_back(static_cast<int>(idx[i]), static_cast<int>(idx[i + 1]),
                                     static_cast<int>(idx[i + 2]));
        piece.parts.push_back(*part);
      }
      if (piece.normals.empty()) piece.compute_normals();
      mesh.append(piece);
    }
  }
  return checked(std::move(mesh), path);
}

}  // namespace procspace
