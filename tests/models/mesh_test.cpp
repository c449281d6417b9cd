#include "procspace/models/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/mesh_metrics.hpp"
#include "procspace/models/error.hpp"

namespace procspace {
namespace {

Mesh triangle() {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.normals.assign(3, Eigen::Vector3f::UnitZ());
  m.triangles = {{0, 1, 2}};
  m.parts = {Part::kPanel};
  return m;
}

void expect_invalid(const Mesh& m, const std::string& needle) {
  try {
    m.validate();
    ADD_FAILURE() << "validate() passed; expected an error naming '" << needle << "'";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Mesh, ValidTriangle) {
  EXPECT_NO_THROW(triangle().validate());
  EXPECT_NO_THROW(Mesh().validate());
  EXPECT_NO_THROW(test::sample_mesh().validate());
}

TEST(Mesh, ValidateNamesEachProblem) {
  Mesh m = triangle();
  m.normals.pop_back();
  expect_invalid(m, "2 normals for 3 positions");

  m = triangle();
  m.parts.push_back(Part::kRod);
  expect_invalid(m, "2 part ids for 1 triangles");

  m = triangle();
  m.triangles[0][2] = 3;
  expect_invalid(m, "index 3 outside [0, 3)");

  m = triangle();
  m.triangles[0][0] = -1;
  expect_invalid(m, "index -1");

  m = triangle();
  m.positions[1].x() = std::nanf("");
  expect_invalid(m, "position 1");

  m = triangle();
  m.normals[2] = Eigen::Vector3f(0, 0, 2);
  expect_invalid(m, "normal 2");

  m = triangle();
  m.normals[0] = Eigen::Vector3f(0, 0, INFINITY);
  expect_invalid(m, "normal 0");

  m = triangle();
  m.parts[0] = static_cast<Part>(kPartCount);
  expect_invalid(m, "unknown part id 7");
}

TEST(Mesh, MaterialsHaveNamesAndColours) {
  for (int i = 0; i < kPartCount; ++i) {
    const Material& mat = material(static_cast<Part>(i));
    EXPECT_FALSE(std::string(mat.name).empty());
    for (float c : mat.color) {
      EXPECT_GE(c, 0.0f);
      EXPECT_LE(c, 1.0f);
    }
  }
  EXPECT_STREQ(material(Part::kLeaf).name, "leaf");
  EXPECT_THROW(material(static_cast<Part>(kPartCount)), ValidationError);
}

TEST(Mesh, AppendOffsetsIndices) {
  Mesh a = triangle();
  Mesh b = triangle();
  b.parts[0] = Part::kLeaf;
  a.append(b);
  ASSERT_EQ(a.vertex_count(), 6u);
  ASSERT_EQ(a.triangle_count(), 2u);
  EXPECT_EQ(a.triangles[1], Eigen::Vector3i(3, 4, 5));
  EXPECT_EQ(a.parts[1], Part::kLeaf);
  EXPECT_NO_THROW(a.validate());
}

TEST(Mesh, Bounds) {
  EXPECT_EQ(Mesh().bounds().first, Eigen::Vector3f::Zero());
  Mesh m = triangle();
  m.positions[2] = Eigen::Vector3f(-2, 3, 0.5f);
  const auto [lo, hi] = m.bounds();
  EXPECT_EQ(lo, Eigen::Vector3f(-2, 0, 0));
  EXPECT_EQ(hi, Eigen::Vector3f(1, 3, 0.5f));
}

TEST(Mesh, ComputeNormalsFollowsWinding) {
  Mesh m = triangle();
  m.normals.assign(3, Eigen::Vector3f::UnitX());
  m.compute_normals();
  for (const Eigen::Vector3f& n : m.normals) EXPECT_NEAR((n - Eigen::Vector3f::UnitZ()).norm(), 0.0f, 1e-6f);
  std::swap(m.triangles[0][1], m.triangles[0][2]);
  m.compute_normals();
  for (const Eigen::Vector3f& n : m.normals) EXPECT_NEAR((n + Eigen::Vector3f::UnitZ()).norm(), 0.0f, 1e-6f);
}

TEST(Mesh, ComputeNormalsGivesUnitNormalForUnusedVertex) {
  Mesh m = triangle();
  m.positions.emplace_back(5, 5, 5);
  m.compute_normals();
  EXPECT_NEAR(m.normals[3].norm(), 1.0f, 1e-6f);
  EXPECT_NO_THROW(m.validate());
}

}  // namespace
}  // namespace procspace
