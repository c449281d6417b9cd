#include "procspace/features/textons.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <utility>
#include <vector>

#include "../../features/src/textons_reference.hpp"
#include "procspace/models/error.hpp"

namespace procspace {
namespace {

// Stripes of `period` pixels along x (vertical bars), shifted by `phase`.
Image stripes(int size, int period, int phase = 0) {
  Image m(size, size, 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) m.at(x, y) = ((x + phase) / period) % 2 ? 200 : 60;
  return m;
}

Image checker(int size, int period) {
  Image m(size, size, 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) m.at(x, y) = ((x / period) + (y / period)) % 2 ? 200 : 60;
  return m;
}

Image spots(int size, int period) {
  Image m(size, size, 1, 60);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int dx = x % period - period / 2, dy = y % period - period / 2;
      if (dx * dx + dy * dy <= 4) m.at(x, y) = 220;
    }
  return m;
}

TextonDictionary small_dictionary() {
  TextonOptions o;
  o.textons = 8;
  o.pixels_per_image = 500;
  const Image all(64, 64, 1, 255);
  return learn_textons({stripes(64, 4), checker(64, 4), spots(64, 8), Image(64, 64, 1, 128)},
                       {all, all, all, all}, o, "test textures");
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(PROCSPACE_BINARY_DIR) / ("textons_test_" + name)).string();
}

TEST(Textons, ResponsesHaveOneRowPerPixelAndFlatImagesOnlyExciteTheGaussian) {
  const Image flat(32, 24, 1, 128);
  const auto r = filter_responses(flat);
  ASSERT_EQ(r.size(), 32u * 24u * kFilterCount);
  for (size_t p = 0; p < 32u * 24u; ++p) {
    for (int f = 0; f + 1 < kFilterCount; ++f)
      EXPECT_NEAR(r[p * kFilterCount + f], 0.0f, 1e-5f) << "filter " << f;
    // Gaussian of 128/255 after contrast normalization log(1 + g / 0.03).
    EXPECT_NEAR(r[p * kFilterCount + kFilterCount - 1], std::log1p(128.0 / 255.0 / 0.03), 1e-4);
  }
  for (float v : filter_responses(stripes(32, 3))) EXPECT_TRUE(std::isfinite(v));
  EXPECT_THROW(filter_responses(Image()), Error);
  EXPECT_THROW(filter_responses(Image(4, 4, 3)), Error);
}

// The shared-DFT path against one cv::filter2D call a filter, bit for bit: sizes with one DFT tile (128, the
// features' size), several tiles (256), odd shapes and images smaller than the largest kernel (37 px).
TEST(Textons, ResponsesEqualFilter2DFilterByFilterBitForBit) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<Image> images = {stripes(128, 5), checker(128, 7), spots(64, 8), Image(32, 24, 1, 128)};
  for (const auto& [w, h] :
       std::vector<std::pair<int, int>>{{128, 128}, {256, 256}, {200, 77}, {16, 16}, {45, 300}}) {
    Image noise(w, h, 1);
    for (uint8_t& p : noise.pixels) p = static_cast<uint8_t>(byte(rng));
    images.push_back(noise);
  }
  for (const Image& image : images) {
    const std::vector<float> fast = filter_responses(image), plain = filter_responses_by_filter2d(image);
    ASSERT_EQ(fast.size(), plain.size());
    size_t differ = 0;
    for (size_t i = 0; i < fast.size(); ++i) differ += std::memcmp(&fast[i], &plain[i], sizeof(float)) != 0;
    EXPECT_EQ(differ, 0u) << image.width << "x" << image.height << ": " << differ << " of " << fast.size();
  }
}

TEST(Textons, LearningIsDeterministic) {
  const TextonDictionary a = small_dictionary(), b = small_dictionary();
  EXPECT_EQ(a.count(), 8);
  EXPECT_EQ(a.centers, b.centers);
  EXPECT_NO_THROW(a.validate());
}

TEST(Textons, HistogramSeparatesTextures) {
  const TextonDictionary d = small_dictionary();
  const Image all(64, 64, 1, 255);
  const auto s1 = texton_histogram(stripes(64, 4), all, d), s2 = texton_histogram(stripes(64, 4, 2), all, d);
  const auto c = texton_histogram(checker(64, 4), all, d), p = texton_histogram(spots(64, 8), all, d);
  ASSERT_EQ(s1.size(), 8u);
  float total = 0.0f;
  for (float v : s1) total += v;
  EXPECT_NEAR(total, 1.0f, 1e-5f);
  auto l1 = [](const std::vector<float>& a, const std::vector<float>& b) {
    float s = 0.0f;
    for (size_t i = 0; i < a.size(); ++i) s += std::abs(a[i] - b[i]);
    return s;
  };
  EXPECT_LT(l1(s1, s2), 0.25f * l1(s1, c));
  EXPECT_LT(l1(s1, s2), 0.25f * l1(s1, p));
  EXPECT_GT(l1(c, p), 0.5f);
}

TEST(Textons, HistogramCountsOnlyMaskPixels) {
  const TextonDictionary d = small_dictionary();
  Image half(64, 64, 1, 0);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 32; ++x) half.at(x, y) = 255;
  // Left half stripes, right half flat: the mask sees only stripes (away from the seam).
  Image mixed = stripes(64, 4);
  for (int y = 0; y < 64; ++y)
    for (int x = 32; x < 64; ++x) mixed.at(x, y) = 128;
  const auto h = texton_histogram(mixed, half, d);
  const auto flat = texton_histogram(Image(64, 64, 1, 128), Image(64, 64, 1, 255), d);
  int flat_texton = 0;
  for (int t = 0; t < d.count(); ++t)
    if (flat[t] > flat[flat_texton]) flat_texton = t;
  EXPECT_NEAR(flat[flat_texton], 1.0f, 1e-5f);
  EXPECT_LT(h[flat_texton], 0.2f);
  const auto none = texton_histogram(mixed, Image(64, 64, 1, 0), d);
  for (float v : none) EXPECT_EQ(v, 0.0f);
  EXPECT_THROW(texton_histogram(mixed, Image(32, 32, 1, 255), d), Error);
}

TEST(Textons, LearningNeedsEnoughPixels) {
  TextonOptions o;
  o.textons = 50;
  Image mask(16, 16, 1, 0);
  mask.at(3, 3) = 255;
  EXPECT_THROW(learn_textons({Image(16, 16, 1, 128)}, {mask}, o, "x"), Error);
  EXPECT_THROW(learn_textons({Image(16, 16, 1, 128)}, {}, o, "x"), Error);
}

TEST(Textons, JsonRoundTripAndValidation) {
  const TextonDictionary d = small_dictionary();
  const std::string path = temp_path("roundtrip.json");
  write_texton_dictionary(d, path);
  const TextonDictionary back = read_texton_dictionary(path);
  EXPECT_EQ(back.count(), d.count());
  EXPECT_EQ(back.source, "test textures");
  ASSERT_EQ(back.centers.size(), d.centers.size());
  for (size_t i = 0; i < d.centers.size(); ++i) EXPECT_FLOAT_EQ(back.centers[i], d.centers[i]);

  auto write = [](const std::string& p, const std::string& text) { std::ofstream(p) << text; };
  const std::string bad = temp_path("bad.json");
  write(bad, "{\"format\": \"procspace-textons\", \"version\": 2}");
  EXPECT_THROW(read_texton_dictionary(bad), FormatError);
  write(bad,
        "{\"format\": \"procspace-textons\", \"version\": 1, \"filter_bank\": \"lm-small-20\", \"filters\": "
        "20, "
        "\"textons\": 1, \"centers\": [[1, 2]]}");
  EXPECT_THROW(read_texton_dictionary(bad), FormatError);
  write(bad,
        "{\"format\": \"procspace-textons\", \"version\": 1, \"filter_bank\": \"other\", \"filters\": 20, "
        "\"textons\": 0, \"centers\": []}");
  EXPECT_THROW(read_texton_dictionary(bad), FormatError);
  write(bad, "not json");
  EXPECT_THROW(read_texton_dictionary(bad), FormatError);
  EXPECT_THROW(read_texton_dictionary(temp_path("missing.json")), IoError);

  TextonDictionary nan = d;
  nan.centers[3] = std::nanf("");
  EXPECT_THROW(nan.validate(), ValidationError);
  EXPECT_THROW(write_texton_dictionary(nan, path), ValidationError);
}

}  // namespace
}  // namespace procspace
