// Bundle manifests that point outside the weights or the folder: refused with errors naming the field,
// never read out of bounds (issue 16); the checksum is standard FNV-1a 64, the old basis still reads.
#include "procspace/train/bundle.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "procspace/models/error.hpp"

namespace procspace::train {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A params-only bundle with small, deterministic weights: no training needed.
Bundle small_bundle() {
  Bundle b;
  b.model = "synthetic";
  b.spec_hash = "0123456789abcdef";
  b.architecture = Architecture::from_input(4, 0, 3);
  b.inputs = InputMode::kParams;
  b.denoise = DenoiseMode::kNone;
  const Architecture& a = b.architecture;
  const std::vector<std::pair<int, int>> shapes{{a.h1, a.input_dim()}, {a.h2, a.h1}, {a.code, a.h2},
                                                {a.h2, a.code},        {a.h1, a.h2}, {a.input_dim(), a.h1}};
  float value = 0.0f;
  for (size_t k = 0; k < shapes.size(); ++k) {
    DenseLayer l;
    l.weight = Eigen::MatrixXf(shapes[k].first, shapes[k].second);
    for (Eigen::Index i = 0; i < l.weight.size(); ++i) l.weight.data()[i] = std::sin(value += 0.37f) * 0.1f;
    l.bias = Eigen::VectorXf::Constant(shapes[k].first, 0.01f * float(k));
    l.activation = k == 5 ? Activation::kLinear : Activation::kTanh;
    (k < 3 ? b.encoder : b.decoder).push_back(l);
  }
  b.input_mean = Eigen::VectorXf::Constant(a.input_dim(), 0.5f);
  b.input_scale = Eigen::VectorXf::Constant(a.input_dim(), 0.25f);
  b.latent_min = Eigen::VectorXf::Constant(3, -1.0f);
  b.latent_max = Eigen::VectorXf::Constant(3, 1.0f);
  return b;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void spit(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

std::string fnv1a64(const std::string& bytes, uint64_t basis) {
  uint64_t h = basis;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

class BundleFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("procspace_bundle_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    dir_ = root_ / "bundle";
    write_bundle(small_bundle(), dir_.string());
  }
  void TearDown() override { fs::remove_all(root_); }

  json manifest() const { return json::parse(slurp(dir_ / "manifest.json")); }
  void set_manifest(const json& m) const { spit(dir_ / "manifest.json", m.dump(1)); }
  // Edits the manifest, then expects a FormatError naming `needle`, and the bundle files unchanged.
  void expect_refused(const std::function<void(json&)>& edit, const std::string& needle) const {
    json m = manifest();
    edit(m);
    set_manifest(m);
    const std::string manifest_bytes = slurp(dir_ / "manifest.json");
    const std::string weights_bytes = slurp(dir_ / "weights.bin");
    try {
      read_bundle(dir_.string());
      ADD_FAILURE() << "bundle loaded; expected a FormatError naming '" << needle << "'";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_EQ(slurp(dir_ / "manifest.json"), manifest_bytes);
    EXPECT_EQ(slurp(dir_ / "weights.bin"), weights_bytes);
  }
  static json& tensor(json& m, size_t k) { return m["weights"]["tensors"][k]; }

  fs::path root_, dir_;
};

TEST_F(BundleFiles, OffsetsThatWrapOrRunPastTheEndAreRefused) {
  const json original = manifest();
  // offset + count * 4 wraps to a small number for offsets near 2^64.
  for (const uint64_t offset : {18446744073709551612ull, 18446744073709551600ull, 9223372036854775808ull}) {
    expect_refused([&](json& m) { tensor(m, 11)["offset"] = offset; }, "runs past the end");
    set_manifest(original);
  }
  expect_refused([](json& m) { tensor(m, 0)["offset"] = -4; }, "'offset'");
  set_manifest(original);
  expect_refused([](json& m) { tensor(m, 0)["offset"] = 2.5; }, "'offset'");
}

TEST_F(BundleFiles, TensorsMustTileTheWeightsExactly) {
  const json original = manifest();
  // Tensor 1 moved onto tensor 0: both lie inside the file, but they overlap and leave a gap.
  expect_refused([](json& m) { tensor(m, 1)["offset"] = tensor(m, 0)["offset"]; }, "overlaps");
  set_manifest(original);
  // Two tensors swapped: in bounds, no overlap, but not where their sizes say they are.
  expect_refused(
      [](json& m) {
        const json a = tensor(m, 2)["offset"];
        tensor(m, 2)["offset"] = tensor(m, 3)["offset"];
        tensor(m, 3)["offset"] = a;
      },
      "tensor");
  set_manifest(original);
  // Extra bytes no tensor covers (the byte count and checksum updated to match).
  std::string w = slurp(dir_ / "weights.bin");
  w += std::string(8, '\0');
  spit(dir_ / "weights.bin", w);
  expect_refused(
      [&](json& m) {
        m["weights"]["bytes"] = w.size();
        m["weights"]["fnv1a64"] = fnv1a64(w, 14695981039346656037ull);
      },
      "tile the file");
}

TEST_F(BundleFiles, ShapesAreCheckedAgainstTheArchitecture) {
  const json original = manifest();
  expect_refused([](json& m) { tensor(m, 0)["shape"][0] = 17.5; }, "'shape'");
  set_manifest(original);
  expect_refused([](json& m) { tensor(m, 0)["shape"] = json::array({1, 1}); }, "expected");
  set_manifest(original);
  expect_refused([](json& m) { m["architecture"]["h1"] = 4294967312ull; }, "'h1'");
  set_manifest(original);
  expect_refused([](json& m) { m["version"] = 4294967298ull; }, "'version'");
}

TEST_F(BundleFiles, WeightsFileMustStayInsideTheBundle) {
  fs::copy_file(dir_ / "weights.bin", root_ / "outside.bin");
  const json original = manifest();
  expect_refused([](json& m) { m["weights"]["file"] = "../outside.bin"; }, "'..'");
  set_manifest(original);
  expect_refused([&](json& m) { m["weights"]["file"] = (root_ / "outside.bin").string(); }, "absolute");
  set_manifest(original);
  fs::create_symlink(root_ / "outside.bin", dir_ / "link.bin");
  expect_refused([](json& m) { m["weights"]["file"] = "link.bin"; }, "outside the bundle folder");
  set_manifest(original);
  // A symlink that stays inside is fine.
  fs::rename(dir_ / "weights.bin", dir_ / "real.bin");
  fs::create_symlink("real.bin", dir_ / "weights.bin");
  EXPECT_NO_THROW(read_bundle(dir_.string()));
}

TEST_F(BundleFiles, DuplicateKeysAreRefused) {
  std::string text = slurp(dir_ / "manifest.json");
  const size_t at = text.find("\"c\":");
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "\"c\": 0.5, ");
  spit(dir_ / "manifest.json", text);
  try {
    read_bundle(dir_.string());
    ADD_FAILURE() << "a manifest with 'c' twice loaded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("'c' is given twice"), std::string::npos) << e.what();
  }
}

TEST_F(BundleFiles, ChecksumIsStandardFnv1a64AndTheOldBasisStillReads) {
  const std::string w = slurp(dir_ / "weights.bin");
  EXPECT_EQ(fnv1a64("a", 14695981039346656037ull), "af63dc4c8601ec8c");  // published FNV-1a 64 test vector
  EXPECT_EQ(manifest()["weights"]["fnv1a64"], fnv1a64(w, 14695981039346656037ull));
  json m = manifest();
  m["weights"]["fnv1a64"] = fnv1a64(w, 1469598103934665603ull);  // what bundles before the fix hold
  set_manifest(m);
  EXPECT_NO_THROW(read_bundle(dir_.string()));
  expect_refused([](json& m) { m["weights"]["fnv1a64"] = "0000000000000000"; }, "checksum");
}

TEST_F(BundleFiles, ADatasetManifestIsNotABundle) {
  expect_refused([](json& m) { m["format"] = "procspace-dataset"; },
                 "this is a dataset, not a trained bundle");
}

TEST(ShippedBundles, StillLoad) {
  for (const char* name : {"containers", "trees"}) {
    const fs::path dir = fs::path(PROCSPACE_SOURCE_DIR) / "data" / "bundles" / name;
    if (!fs::exists(dir / "manifest.json")) GTEST_SKIP() << dir << " is not in this checkout";
    EXPECT_NO_THROW(read_bundle(dir.string())) << name;
  }
}

}  // namespace
}  // namespace procspace::train
