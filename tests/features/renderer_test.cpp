#include "procspace/features/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "common/mesh_metrics.hpp"
#include "common/renderer_fixture.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/geometry.hpp"

namespace procspace {
namespace {

Mesh unit_cube() {
  return test::box_mesh(Eigen::Vector3f::Constant(-0.5f), Eigen::Vector3f::Constant(0.5f));
}

// Unit sphere at the origin as a tube of `rings` latitude circles (vertices all at radius 1).
Mesh uv_sphere(int rings = 48, int sides = 48) {
  std::vector<Ring> path;
  for (int i = 1; i < rings; ++i) {
    const float theta = static_cast<float>(M_PI) * static_cast<float>(rings - i) / static_cast<float>(rings);
    path.push_back(Ring{Eigen::Vector3f(0, std::cos(theta), 0), Eigen::Vector3f::UnitX(),
                        -Eigen::Vector3f::UnitZ(), std::sin(theta), std::sin(theta)});
  }
  Mesh m;
  add_tube(path, sides, Part::kBody, m);
  return m;
}

// Capped cylinder of radius 0.25 from y = -1 to y = 1.
Mesh tube() {
  Mesh m;
  add_tube(
      {Ring{Eigen::Vector3f(0, -1, 0), Eigen::Vector3f::UnitX(), -Eigen::Vector3f::UnitZ(), 0.25f, 0.25f},
       Ring{Eigen::Vector3f(0, 1, 0), Eigen::Vector3f::UnitX(), -Eigen::Vector3f::UnitZ(), 0.25f, 0.25f}},
      32, Part::kRod, m);
  return m;
}

Mesh transformed(Mesh m, float scale, const Eigen::Vector3f& offset) {
  for (Eigen::Vector3f& p : m.positions) p = scale * p + offset;
  return m;
}

double coverage(const Image& mask) {
  size_t on = 0;
  for (uint8_t v : mask.pixels) on += v != 0;
  return static_cast<double>(on) / static_cast<double>(mask.pixels.size());
}

size_t differing_pixels(const Image& a, const Image& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) n += a.pixels[i] != b.pixels[i];
  return n;
}

double iou(const Image& a, const Image& b) {
  size_t both = 0, either = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    both += a.pixels[i] && b.pixels[i];
    either += a.pixels[i] || b.pixels[i];
  }
  return either == 0 ? 1.0 : static_cast<double>(both) / static_cast<double>(either);
}

Eigen::Vector2d centroid(const Image& mask) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double n = 0;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      if (mask.at(x, y)) {
        sum += Eigen::Vector2d(x + 0.5, y + 0.5);
        n += 1;
      }
  return sum / n;
}

View ortho(const Eigen::Vector3f& direction) {
  return View{direction, Eigen::Vector3f::UnitY(), true};
}

using test::RendererTest;

// Threads of this process that llvmpipe named for its rasterizer ("llvmpipe-<i>").
int llvmpipe_threads() {
  int n = 0;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::string name;
    std::ifstream(task.path() / "comm") >> name;
    n += name.rfind("llvmpipe", 0) == 0;
  }
  return n;
}

// Unless LP_NUM_THREADS says otherwise, a context rasterizes on its calling thread (osmesa_renderer.cpp).
TEST(RendererThreads, RasterizeOnTheCallingThreadUnlessLpNumThreadsIsSet) {
  const char* set = std::getenv("LP_NUM_THREADS");
  if (set != nullptr && std::string(set) != "0") GTEST_SKIP() << "LP_NUM_THREADS=" << set << " is set here";
  std::unique_ptr<Renderer> renderer;
  try {
    renderer = make_offscreen_renderer();
  } catch (const Error& e) {
    GTEST_SKIP() << "no offscreen GL context: " << e.what();
  }
  ASSERT_NE(std::getenv("LP_NUM_THREADS"), nullptr);
  EXPECT_STREQ(std::getenv("LP_NUM_THREADS"), "0");
  EXPECT_EQ(renderer->silhouette(unit_cube(), front_view(), 32).pixels.size(), 32u * 32u);
  EXPECT_EQ(llvmpipe_threads(), 0);
}

TEST_F(RendererTest, InfoNamesBackendAndGlVersion) {
  const std::string info = renderer().info();
  EXPECT_NE(info.find("OSMesa"), std::string::npos) << info;
  EXPECT_EQ(info.find("(null)"), std::string::npos) << info;
}

TEST_F(RendererTest, SilhouetteIsBinaryMaskOfRequestedSize) {
  const Image mask = renderer().silhouette(unit_cube(), three_quarter_view(), 96);
  EXPECT_EQ(mask.width, 96);
  EXPECT_EQ(mask.height, 96);
  EXPECT_EQ(mask.channels, 1);
  for (uint8_t v : mask.pixels) ASSERT_TRUE(v == 0 || v == 255) << int(v);
  EXPECT_GT(coverage(mask), 0.1);
}

// Expected fractions: the bounding sphere's diameter spans the frame. Tolerance 0.01 of the frame
// (polygonal approximation and pixel rounding at 128 x 128).
TEST_F(RendererTest, CubeSilhouetteAreas) {
  // Square of side a in a frame of side sqrt(3) a: 1/3.
  EXPECT_NEAR(coverage(renderer().silhouette(unit_cube(), ortho(Eigen::Vector3f::UnitZ()), 128)), 1.0 / 3.0,
              0.01);
  // Regular hexagon of area sqrt(3) a^2 in the same frame: 1/sqrt(3).
  EXPECT_NEAR(coverage(renderer().silhouette(unit_cube(), ortho(Eigen::Vector3f::Ones()), 128)),
              1.0 / std::sqrt(3.0), 0.01);
}

TEST_F(RendererTest, SphereSilhouetteIsInscribedDisc) {
  for (const View& view : {three_quarter_view(), ortho(Eigen::Vector3f::UnitX()),
                           View{Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ(), true}}) {
    const Image mask = renderer().silhouette(uv_sphere(), view, 128);
    EXPECT_NEAR(coverage(mask), M_PI / 4.0, 0.015);
    const Eigen::Vector2d c = centroid(mask);
    EXPECT_NEAR(c.x(), 64.0, 0.5);
    EXPECT_NEAR(c.y(), 64.0, 0.5);
  }
}

TEST_F(RendererTest, TubeSilhouetteArea) {
  // 0.5 x 2 rectangle in a frame of side 2 sqrt(1 + 0.25^2).
  EXPECT_NEAR(coverage(renderer().silhouette(tube(), ortho(Eigen::Vector3f::UnitZ()), 128)), 1.0 / 4.25,
              0.01);
  // Seen along its axis: a disc of radius 0.25 in the same frame.
  const View along{Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ(), true};
  EXPECT_NEAR(coverage(renderer().silhouette(tube(), along, 128)), M_PI * 0.0625 / 4.25, 0.01);
}

// Pixels on in column x (vertical) or row y (horizontal).
int column_count(const Image& mask, int x) {
  int n = 0;
  for (int y = 0; y < mask.height; ++y) n += mask.at(x, y) != 0;
  return n;
}
int row_count(const Image& mask, int y) {
  int n = 0;
  for (int x = 0; x < mask.width; ++x) n += mask.at(x, y) != 0;
  return n;
}

TEST_F(RendererTest, ImageAxesFollowView) {
  // From +Z with +Y up, +X is on the right and +Y in the top rows: a small box beside a unit cube shows as
  // the end of the silhouette with the smaller extent (16 pixels against the cube's 40).
  Mesh right = unit_cube();
  right.append(test::box_mesh(Eigen::Vector3f(2, -0.2f, -0.2f), Eigen::Vector3f(2.4f, 0.2f, 0.2f)));
  const Image a = renderer().silhouette(right, front_view(), 128);
  int first = 0, last = 127;
  while (first < 127 && column_count(a, first) == 0) ++first;
  while (last > 0 && column_count(a, last) == 0) --last;
  EXPECT_LT(column_count(a, last - 1), 20);
  EXPECT_GT(column_count(a, first + 1), 35);

  Mesh up = unit_cube();
  up.append(test::box_mesh(Eigen::Vector3f(-0.2f, 2, -0.2f), Eigen::Vector3f(0.2f, 2.4f, 0.2f)));
  const Image b = renderer().silhouette(up, front_view(), 128);
  int top = 0, bottom = 127;
  while (top < 127 && row_count(b, top) == 0) ++top;
  while (bottom > 0 && row_count(b, bottom) == 0) --bottom;
  EXPECT_LT(row_count(b, top + 1), 20);
  EXPECT_GT(row_count(b, bottom - 1), 35);
}

TEST_F(RendererTest, SilhouettesAreDeterministic) {
  const Mesh mesh = transformed(uv_sphere(16, 12), 1.0f, Eigen::Vector3f(0.3f, 0, 0));
  Mesh shape = unit_cube();
  shape.append(mesh);
  const Image first = renderer().silhouette(shape, three_quarter_view(), 128);
  renderer().silhouette(tube(), front_view(), 64);  // rebinds another buffer size in between
  EXPECT_EQ(first.pixels, renderer().silhouette(shape, three_quarter_view(), 128).pixels);
  EXPECT_EQ(first.pixels, make_offscreen_renderer()->silhouette(shape, three_quarter_view(), 128).pixels);
}

TEST_F(RendererTest, BatchSilhouettesEqualSingleOnes) {
  Mesh shape = unit_cube();
  shape.append(tube());
  const std::vector<View> views = {three_quarter_view(), front_view(),
                                   ortho(Eigen::Vector3f(1, 0.2f, -0.5f))};
  const std::vector<Image> batch = renderer().silhouettes(shape, views, 96);
  ASSERT_EQ(batch.size(), views.size());
  for (size_t i = 0; i < views.size(); ++i)
    EXPECT_EQ(batch[i].pixels, renderer().silhouette(shape, views[i], 96).pixels) << i;
  EXPECT_TRUE(renderer().silhouettes(shape, {}, 96).empty());
  EXPECT_THROW(renderer().silhouettes(Mesh{}, views, 96), Error);
  // Shaded frames (client-side arrays) still work after the batch's buffer objects.
  EXPECT_NE(renderer().shaded(shape, front_view(), 32, 32).pixels,
            Image(32, 32, 3, kShadedBackground).pixels);
}

TEST_F(RendererTest, RenderersInterleaveOnOneThread) {
  auto other = make_offscreen_renderer();
  const Image a = renderer().silhouette(unit_cube(), three_quarter_view(), 64);
  const Image b = other->silhouette(tube(), three_quarter_view(), 64);
  EXPECT_EQ(renderer().silhouette(unit_cube(), three_quarter_view(), 64).pixels, a.pixels);
  EXPECT_EQ(other->silhouette(tube(), three_quarter_view(), 64).pixels, b.pixels);
  EXPECT_NE(a.pixels, b.pixels);
}

TEST_F(RendererTest, OneRendererPerThreadGivesSameImages) {
  const Mesh mesh = tube();
  const Image expected = renderer().silhouette(mesh, three_quarter_view(), 128);
  std::vector<Image> results(2);
  std::vector<std::thread> threads;
  for (Image& result : results)
    threads.emplace_back(
        [&] { result = make_offscreen_renderer()->silhouette(mesh, three_quarter_view(), 128); });
  for (std::thread& t : threads) t.join();
  for (const Image& result : results) EXPECT_EQ(result.pixels, expected.pixels);
}

// Scaling and moving the mesh changes only rounding in the normalization: at most 0.3% of the frame's
// pixels (about 50 at 128 x 128, on the boundary) may differ.
TEST_F(RendererTest, SilhouettesAreSizeAndPositionInvariant) {
  Mesh shape = unit_cube();
  shape.append(tube());
  const Image reference = renderer().silhouette(shape, three_quarter_view(), 128);
  for (float scale : {2.0f, 0.5f, 3.7f}) {
    const Image moved = renderer().silhouette(transformed(shape, scale, Eigen::Vector3f(3, -1, 7)),
                                              three_quarter_view(), 128);
    EXPECT_LE(differing_pixels(reference, moved), 0.003 * 128 * 128) << "scale " << scale;
    EXPECT_GE(iou(reference, moved), 0.98) << "scale " << scale;
  }
}

TEST_F(RendererTest, AntipodalSilhouettesAreMirrorImages) {
  Mesh shape = unit_cube();
  shape.append(test::box_mesh(Eigen::Vector3f(0.5f, 0.5f, -0.1f), Eigen::Vector3f(1.5f, 0.7f, 0.1f)));
  shape.append(test::box_mesh(Eigen::Vector3f(-0.1f, -0.5f, 0.5f), Eigen::Vector3f(0.1f, -0.2f, 1.2f)));
  const Eigen::Vector3f d = Eigen::Vector3f(0.6f, 0.3f, 0.8f);
  const Image a = renderer().silhouette(shape, ortho(d), 128);
  const Image b = renderer().silhouette(shape, ortho(-d), 128);
  Image mirrored = b;
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) mirrored.at(x, y) = b.at(b.width - 1 - x, y);
  EXPECT_GE(iou(a, mirrored), 0.98);
  EXPECT_LT(iou(a, b), 0.9);  // the shape is not symmetric, so the mirror matters
}

TEST_F(RendererTest, BadInputsThrowClearErrors) {
  const auto message = [&](auto&& call) {
    try {
      call();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { renderer().silhouette(Mesh{}, front_view(), 64); }).find("empty mesh"),
            std::string::npos);
  EXPECT_NE(message([&] { renderer().shaded(Mesh{}, front_view(), 64, 64); }).find("empty mesh"),
            std::string::npos);
  Mesh point = unit_cube();
  for (Eigen::Vector3f& p : point.positions) p = Eigen::Vector3f(1, 2, 3);
  EXPECT_NE(message([&] { renderer().silhouette(point, front_view(), 64); }).find("degenerate"),
            std::string::npos);
  Mesh broken = unit_cube();
  broken.normals.pop_back();
  EXPECT_THROW(renderer().silhouette(broken, front_view(), 64), ValidationError);
  EXPECT_NE(message([&] { renderer().silhouette(unit_cube(), front_view(), 0); }).find("outside"),
            std::string::npos);
  EXPECT_THROW(renderer().shaded(unit_cube(), front_view(), 64, Renderer::kMaxRenderSize + 1), Error);
  EXPECT_NE(message([&] {
              renderer().silhouette(unit_cube(), ortho(Eigen::Vector3f::Zero()), 64);
            }).find("direction"),
            std::string::npos);
  EXPECT_NE(message([&] {
              renderer().silhouette(unit_cube(), ortho(Eigen::Vector3f(0, 2, 0)), 64);
            }).find("parallel"),
            std::string::npos);
}

TEST_F(RendererTest, ShadedShowsPartColoursOnBackground) {
  Mesh shape = test::box_mesh(Eigen::Vector3f(-1, -0.5f, -0.5f), Eigen::Vector3f(0, 0.5f, 0.5f),
                              Part::kBody);  // orange
  shape.append(test::box_mesh(Eigen::Vector3f(0, -0.5f, -0.5f), Eigen::Vector3f(1, 0.5f, 0.5f),
                              Part::kPanel));  // blue
  const Image image = renderer().shaded(shape, front_view(), 160, 100);
  ASSERT_EQ(image.width, 160);
  ASSERT_EQ(image.height, 100);
  ASSERT_EQ(image.channels, 3);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(image.at(0, 0, c), kShadedBackground, 1);
    EXPECT_NEAR(image.at(159, 99, c), kShadedBackground, 1);
  }
  const int left = 80 - 25, right = 80 + 25, y = 50;
  EXPECT_GT(image.at(left, y, 0), image.at(left, y, 2) + 40);    // body: red > blue
  EXPECT_GT(image.at(right, y, 2), image.at(right, y, 0) + 40);  // panel: blue > red
}

TEST_F(RendererTest, ShadedIsLitAndDeterministic) {
  const Image a = renderer().shaded(uv_sphere(), three_quarter_view(), 128, 128);
  EXPECT_EQ(a.pixels, renderer().shaded(uv_sphere(), three_quarter_view(), 128, 128).pixels);
  // Lambert shading: the sphere is not flat, upper left (key light) brighter than lower right.
  const auto luminance = [&](int x, int y) { return a.at(x, y, 0) + a.at(x, y, 1) + a.at(x, y, 2); };
  EXPECT_GT(luminance(44, 44), luminance(84, 84) + 30);
  // Perspective and orthographic projections differ.
  View flat = three_quarter_view();
  flat.orthographic = true;
  EXPECT_NE(a.pixels, renderer().shaded(uv_sphere(), flat, 128, 128).pixels);
}

TEST_F(RendererTest, ShadedIsAntialiased) {
  const Image image = renderer().shaded(unit_cube(), three_quarter_view(), 128, 128);
  // Supersampled edges leave intermediate values between background and surface on the cube's outline.
  int blended = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 1; x < 128; ++x) {
      const int here = image.at(x, y, 1), left = image.at(x - 1, y, 1);
      if (left == kShadedBackground && here != kShadedBackground && here > 150) ++blended;
    }
  EXPECT_GT(blended, 10);
}

TEST_F(RendererTest, FrontRenderIsGreyWithDistinctParts) {
  Mesh tree =
      test::box_mesh(Eigen::Vector3f(-0.1f, -1, -0.1f), Eigen::Vector3f(0.1f, 0.2f, 0.1f), Part::kBark);
  tree.append(
      test::box_mesh(Eigen::Vector3f(-0.6f, 0.2f, -0.6f), Eigen::Vector3f(0.6f, 1, 0.6f), Part::kLeaf));
  const Image gray = front_render(renderer(), tree, 128);
  ASSERT_EQ(gray.channels, 1);
  ASSERT_EQ(gray.width, 128);
  EXPECT_NEAR(gray.at(2, 2), kShadedBackground, 1);
  const int trunk = gray.at(64, 100), crown = gray.at(64, 30);
  EXPECT_LT(trunk, kShadedBackground - 40);
  EXPECT_LT(crown, kShadedBackground - 40);
  EXPECT_GT(std::abs(trunk - crown), 10);  // bark and leaf keep distinct grey levels
}

TEST_F(RendererTest, FrontRenderSupersamplesByBlockMeans) {
  Mesh tree =
      test::box_mesh(Eigen::Vector3f(-0.1f, -1, -0.1f), Eigen::Vector3f(0.1f, 0.2f, 0.1f), Part::kBark);
  for (int i = 0; i < 5; ++i)  // thin leaves: edges everywhere
    tree.append(test::box_mesh(Eigen::Vector3f(-0.6f + 0.25f * i, 0.2f, -0.1f),
                               Eigen::Vector3f(-0.57f + 0.25f * i, 1, 0.1f), Part::kLeaf));
  const Image fine = front_render(renderer(), tree, 120);
  for (int k : {2, 3}) {
    SCOPED_TRACE(k);
    const Image gray = front_render(renderer(), tree, 120 / k, k);
    ASSERT_EQ(gray.width, 120 / k);
    ASSERT_EQ(gray.channels, 1);
    // Each pixel is its k x k block of the fine render (within the fine render's own rounding), and a
    // block of background stays the background exactly, so the foreground mask keeps its meaning.
    int partial = 0;
    for (int y = 0; y < gray.height; ++y)
      for (int x = 0; x < gray.width; ++x) {
        int sum = 0, background = 0;
        for (int dy = 0; dy < k; ++dy)
          for (int dx = 0; dx < k; ++dx) {
            const int v = fine.at(x * k + dx, y * k + dy);
            sum += v, background += v == kShadedBackground;
          }
        ASSERT_NEAR(gray.at(x, y), static_cast<double>(sum) / (k * k), 1.0) << x << "," << y;
        if (background == k * k) {
          ASSERT_EQ(gray.at(x, y), kShadedBackground);
        }
        partial += background > 0 && background < k * k;
      }
    EXPECT_GT(partial, 20);  // the leaves' edges are blended, not all or nothing
  }
  EXPECT_THROW(front_render(renderer(), tree, 128, 0), Error);
  EXPECT_THROW(front_render(renderer(), tree, Renderer::kMaxRenderSize, 2), Error);
}

}  // namespace
}  // namespace procspace
