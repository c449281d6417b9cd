#include "procspace/models/mesh_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "common/mesh_metrics.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"

namespace fs = std::filesystem;

namespace procspace {
namespace {

constexpr float kTolerance = 1e-6f;  // all three formats store float32 exactly; normals may be renormalized

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "-" + info->name();
    std::replace(name.begin(), name.end(), '/', '-');
    dir_ = (fs::temp_directory_path() / ("procspace-" + name + "-" + std::to_string(getpid()))).string();
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

  std::string dir_;
};

// Triangle corners (position, normal) and part, in triangle order stable-sorted by part: the order every
// reader returns, whatever the vertex indexing of the file.
struct Corner {
  Eigen::Vector3f position, normal;
};
struct SoupTriangle {
  std::array<Corner, 3> corners;
  Part part;
};
std::vector<SoupTriangle> soup(const Mesh& m) {
  std::vector<size_t> order(m.triangle_count());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return m.parts[a] < m.parts[b]; });
  std::vector<SoupTriangle> out;
  for (size_t t : order) {
    SoupTriangle s{{}, m.parts[t]};
    for (int k = 0; k < 3; ++k) s.corners[k] = {m.positions[m.triangles[t][k]], m.normals[m.triangles[t][k]]};
    out.push_back(s);
  }
  return out;
}

void expect_same_shape(const Mesh& expected, const Mesh& actual) {
  ASSERT_NO_THROW(actual.validate());
  const auto a = soup(expected), b = soup(actual);
  ASSERT_EQ(a.size(), b.size());
  for (size_t t = 0; t < a.size(); ++t) {
    EXPECT_EQ(a[t].part, b[t].part) << "triangle " << t;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE((a[t].corners[k].position - b[t].corners[k].position).norm(), kTolerance) << "triangle " << t;
      EXPECT_LE((a[t].corners[k].normal - b[t].corners[k].normal).norm(), kTolerance) << "triangle " << t;
    }
  }
}

// Vertices shared between triangles of different parts, and an unused vertex: the awkward cases.
Mesh shared_vertex_mesh() {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 1}, {9, 9, 9}};
  m.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}, {0, 2, 1}, {0, 3, 2}};
  m.parts = {Part::kLeaf, Part::kBark, Part::kLeaf, Part::kBark, Part::kBase, Part::kBase};
  m.compute_normals();
  return m;
}

class MeshFormat : public MeshIo, public ::testing::WithParamInterface<std::string> {};

TEST_P(MeshFormat, RoundTripsSampleMesh) {
  const Mesh mesh = test::sample_mesh();
  const std::string file = path("sample" + GetParam());
  write_mesh(mesh, file);
  expect_same_shape(mesh, read_mesh(file));
}

TEST_P(MeshFormat, RoundTripsSharedVerticesAcrossParts) {
  Mesh mesh = shared_vertex_mesh();
  const std::string file = path("shared" + GetParam());
  write_mesh(mesh, file);
  expect_same_shape(mesh, read_mesh(file));
}

TEST_P(MeshFormat, RoundTripsEmptyMesh) {
  const std::string file = path("empty" + GetParam());
  write_mesh(Mesh(), file);
  EXPECT_TRUE(read_mesh(file).empty());
}

TEST_P(MeshFormat, WriterValidatesFirstAndLeavesNoFile) {
  Mesh bad = test::sample_mesh();
  bad.triangles[3][1] = static_cast<int>(bad.vertex_count());
  const std::string file = path("bad" + GetParam());
  EXPECT_THROW(write_mesh(bad, file), ValidationError);
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_P(MeshFormat, TruncatedFilesGiveFormatError) {
  const std::string file = path("whole" + GetParam());
  write_mesh(test::sample_mesh(), file);
  const std::string bytes = read_file(file);
  const std::string cut = path("cut" + GetParam());
  for (size_t length : {size_t{0}, size_t{3}, size_t{11}, size_t{20}, bytes.size() / 3, bytes.size() / 2,
                        bytes.size() - 13, bytes.size() - 1}) {
    write_file_atomically(cut, bytes.substr(0, length));
    if (GetParam() == ".obj") {
      // OBJ is line-based: a prefix ending on a line boundary is a valid smaller mesh; any other cut must be
      // caught or read back as a valid mesh, never crash.
      try {
        const Mesh m = read_mesh(cut);
        EXPECT_NO_THROW(m.validate());
      } catch (const FormatError&) {
      }
      continue;
    }
    EXPECT_THROW(read_mesh(cut), FormatError) << "length " << length << " of " << bytes.size();
  }
}

TEST_P(MeshFormat, EveryPrefixAndByteFlipIsReadOrRejected) {
  // Readers never crash or throw anything but FormatError on damaged input; what they accept is valid.
  const std::string file = path("small" + GetParam());
  write_mesh(shared_vertex_mesh(), file);
  const std::string bytes = read_file(file);
  const std::string damaged = path("damaged" + GetParam());
  auto check = [&](const std::string& content, const std::string& what) {
    write_file_atomically(damaged, content);
    try {
      const Mesh m = read_mesh(damaged);
      EXPECT_NO_THROW(m.validate()) << what;
    } catch (const FormatError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << what << ": " << e.what();
    }
  };
  for (size_t length = 0; length < bytes.size(); ++length) check(bytes.substr(0, length), "prefix");
  for (size_t at = 0; at < bytes.size(); ++at) {
    std::string flipped = bytes;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x5a);
    check(flipped, "flip at " + std::to_string(at));
  }
}

INSTANTIATE_TEST_SUITE_P(AllFormats, MeshFormat, ::testing::Values(".obj", ".ply", ".glb"),
                         [](const auto& info) { return info.param.substr(1); });

TEST_F(MeshIo, ObjKeepsVertexIndexingAndWritesMaterials) {
  const Mesh mesh = test::sample_mesh();
  write_obj(mesh, path("box.obj"));
  const Mesh back = read_obj(path("box.obj"));
  EXPECT_EQ(back.vertex_count(), mesh.vertex_count());
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    EXPECT_LE((back.positions[i] - mesh.positions[i]).norm(), kTolerance);
    EXPECT_LE((back.normals[i] - mesh.normals[i]).norm(), kTolerance);  // OBJ carries normals
  }
  const std::string mtl = read_file(path("box.mtl"));
  const std::string obj = read_file(path("box.obj"));
  EXPECT_NE(obj.find("mtllib box.mtl"), std::string::npos);
  for (const char* name : {"rod", "body", "panel"}) {
    EXPECT_NE(mtl.find(std::string("newmtl ") + name), std::string::npos) << name;
    EXPECT_NE(obj.find(std::string("usemtl ") + name), std::string::npos) << name;
  }
  EXPECT_EQ(mtl.find("newmtl leaf"), std::string::npos);  // only the parts the mesh uses
  EXPECT_NE(mtl.find("Kd 0.35 0.55 0.8"), std::string::npos) << mtl;
}

TEST_F(MeshIo, ObjReaderAcceptsPolygonsAndMissingNormals) {
  write_file_atomically(
      path("quad.obj"),
      "# hand written\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nusemtl panel\nf 1/1 2/1 3/1 -1/1\n");
  const Mesh m = read_obj(path("quad.obj"));
  ASSERT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.parts[1], Part::kPanel);
  for (const Eigen::Vector3f& n : m.normals) EXPECT_NEAR((n - Eigen::Vector3f::UnitZ()).norm(), 0.0f, 1e-6f);
}

TEST_F(MeshIo, ObjErrorsNameTheLine) {
  auto expect_line_error = [&](const std::string& text, const std::string& needle) {
    write_file_atomically(path("bad.obj"), text);
    try {
      read_obj(path("bad.obj"));
      ADD_FAILURE() << "no error for: " << text;
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_line_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl body\nf 1 2 4\n", "line 5: vertex index 4");
  expect_line_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "line 4: face before any usemtl");
  expect_line_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl gold\nf 1 2 3\n", "line 4: material 'gold'");
  expect_line_error("v 0 0 nan\n", "line 1: 'nan' is not a finite number");
  expect_line_error("v 0 0\n", "line 1: expected 3 coordinates");
  expect_line_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl body\nf 1 2\n", "line 5: face has 2 vertices");
  expect_line_error("v 0 0 0\ncurv 0 1 1 2\n", "line 2: unsupported statement 'curv'");
  expect_line_error("vn 0 0 0\n", "line 1: normal has zero length");
}

TEST_F(MeshIo, PlyKeepsIndicesAndHasThePartProperty) {
  const Mesh mesh = shared_vertex_mesh();
  write_ply(mesh, path("m.ply"));
  const std::string bytes = read_file(path("m.ply"));
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(bytes.find("property list uchar int vertex_indices\nproperty uchar part\n"), std::string::npos);
  EXPECT_NE(bytes.find("property float nx\n"), std::string::npos);
  const Mesh back = read_ply(path("m.ply"));
  EXPECT_EQ(back.triangles, mesh.triangles);
  EXPECT_EQ(back.parts, mesh.parts);
  ASSERT_EQ(back.vertex_count(), mesh.vertex_count());
  for (size_t i = 0; i < mesh.vertex_count(); ++i) EXPECT_EQ(back.positions[i], mesh.positions[i]);
}

TEST_F(MeshIo, PlyDamagedContentGivesFormatError) {
  write_ply(shared_vertex_mesh(), path("m.ply"));
  const std::string good = read_file(path("m.ply"));
  auto expect_error = [&](std::string bytes, const std::string& needle) {
    write_file_atomically(path("bad.ply"), bytes);
    try {
      read_ply(path("bad.ply"));
      ADD_FAILURE() << "no error, expected '" << needle << "'";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  std::string ascii = good;
  ascii.replace(ascii.find("binary_little_endian"), 20, "ascii");
  expect_error(ascii, "format 'ascii 1.0' unsupported");
  expect_error(good + "xx", "2 bytes after the last face");
  std::string bad_part = good;
  bad_part[bad_part.size() - 1] = 9;
  expect_error(bad_part, "face 5 has unknown part 9");
  std::string bad_index = good;
  bad_index[bad_index.size() - 2] = 0x7f;  // high byte of the last index of the last face
  expect_error(bad_index, "face 5 index");
  std::string huge = good;
  huge.replace(huge.find("element vertex 6"), 16, "element vertex 600000000");
  expect_error(huge, "truncated");
  expect_error("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n", "no end_header");
  expect_error("plyx", "not a PLY file");
}

TEST_F(MeshIo, GlbHasOnePrimitivePerPartWithNamedMaterials) {
  write_glb(shared_vertex_mesh(), path("m.glb"));
  const std::string bytes = read_file(path("m.glb"));
  ASSERT_GT(bytes.size(), 20u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(bytes.size() % 4, 0u);
  const uint32_t json_length = static_cast<unsigned char>(bytes[12]) | static_cast<unsigned char>(bytes[13])
                                                                           << 8;
  const std::string json = bytes.substr(20, json_length);
  for (const char* needle :
       {"\"name\":\"leaf\"", "\"name\":\"bark\"", "\"name\":\"base\"", "\"doubleSided\":true", "\"NORMAL\"",
        "\"POSITION\"", "\"min\"", "\"max\"", "\"componentType\":5125"})
    EXPECT_NE(json.find(needle), std::string::npos) << needle << " in " << json;
  EXPECT_EQ(json.find("\"name\":\"body\""), std::string::npos);
}

TEST_F(MeshIo, GlbDamagedContentGivesFormatError) {
  write_glb(test::sample_mesh(), path("m.glb"));
  const std::string good = read_file(path("m.glb"));
  auto expect_error = [&](const std::string& bytes) {
    write_file_atomically(path("bad.glb"), bytes);
    EXPECT_THROW(read_glb(path("bad.glb")), FormatError);
  };
  std::string bad_version = good;
  bad_version[4] = 1;
  expect_error(bad_version);
  std::string bad_json = good;
  bad_json[21] = '!';
  expect_error(bad_json);
  std::string grown = good;  // header length no longer matches the file
  grown += std::string(4, '\0');
  expect_error(grown);
  // An accessor running past its bufferView: the first bufferView's byteLength becomes 4 (padded with spaces,
  // so the JSON chunk keeps its length).
  std::string shrunk = good;
  const size_t at = shrunk.find("\"byteLength\":") + 13;
  ASSERT_LT(at, shrunk.size());
  const size_t digits = shrunk.find_first_not_of("0123456789", at) - at;
  ASSERT_GT(digits, 1u);
  shrunk.replace(at, digits, "4" + std::string(digits - 1, ' '));
  expect_error(shrunk);
}

TEST_F(MeshIo, DispatchByExtension) {
  const Mesh mesh = test::sample_mesh();
  write_mesh(mesh, path("UPPER.PLY"));
  EXPECT_EQ(read_mesh(path("UPPER.PLY")).triangle_count(), mesh.triangle_count());
  try {
    write_mesh(mesh, path("m.stl"));
    ADD_FAILURE() << "wrote an .stl";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'.stl'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_mesh(path("m.stl")), Error);
  EXPECT_THROW(write_mesh(mesh, path("noextension")), Error);
  EXPECT_THROW(read_mesh(path("missing.obj")), IoError);
}

// ---- Khronos glTF-Validator ----

struct Validation {
  int exit_code;
  std::string output;
};

// Runs tools/validate-gltf.js on the files at once (node starts in about half a second).
Validation run_validator(const std::vector<std::string>& files) {
  std::string command = "node '" + std::string(PROCSPACE_SOURCE_DIR) + "/tools/validate-gltf.js'";
  for (const std::string& f : files) command += " '" + f + "'";
  command += " 2>&1";
  Validation v{-1, ""};
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return v;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) v.output += buffer;
  const int status = pclose(pipe);
  v.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return v;
}

class GltfValidator : public MeshIo {
 protected:
  void SetUp() override {
    MeshIo::SetUp();
    if (std::system("command -v node > /dev/null 2>&1") != 0) GTEST_SKIP() << "node is not installed";
    if (!fs::exists(fs::path(PROCSPACE_SOURCE_DIR) / "tools/node_modules/gltf-validator"))
      GTEST_SKIP() << "tools/node_modules/gltf-validator missing (run scripts/setup)";
  }
  // Writes each mesh as NAME.glb and expects the validator to report 0 errors for every file.
  void expect_valid(const std::vector<std::pair<std::string, Mesh>>& meshes) {
    std::vector<std::string> files;
    for (const auto& [name, mesh] : meshes) {
      files.push_back(path(name + ".glb"));
      write_glb(mesh, files.back());
    }
    const Validation v = run_validator(files);
    EXPECT_EQ(v.exit_code, 0) << v.output;
    for (const std::string& f : files)
      EXPECT_NE(v.output.find(f + ": 0 errors"), std::string::npos) << v.output;
  }
};

TEST_F(GltfValidator, SampleSharedAndEmptyMeshesPass) {
  expect_valid({{"sample", test::sample_mesh()}, {"shared", shared_vertex_mesh()}, {"empty", Mesh()}});
}

TEST_F(GltfValidator, EveryModelPresetPasses) {
  std::vector<std::pair<std::string, Mesh>> meshes;
  for (const std::string& name : model_names()) {
    const ProceduralModel& m = model(name);
    for (const Preset& preset : m.presets())
      meshes.emplace_back(name + "-" + preset.name, m.generate(m.preset(preset.name)));
    meshes.emplace_back(name + "-random", m.generate(m.random(11)));
  }
  expect_valid(meshes);
}

TEST_F(GltfValidator, DetectsABrokenFile) {
  // The check above can fail: a file with its POSITION bounds removed is reported as an error.
  write_glb(test::sample_mesh(), path("good.glb"));
  std::string bytes = read_file(path("good.glb"));
  const size_t at = bytes.find("\"max\":[");
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 7, "\"mox\":[");
  write_file_atomically(path("broken.glb"), bytes);
  const Validation v = run_validator({path("broken.glb")});
  EXPECT_NE(v.exit_code, 0) << v.output;
}

}  // namespace
}  // namespace procspace
