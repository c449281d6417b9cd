// `procspace qmc`, `sample` (a tiny target) and `ctree-plot`, run as the built binary, with bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace procspace::test;

class SamplingCli : public CliTest {};

// The five quartets of ((A,B),C,(D,E)) give back that tree, rooted at C's parent.
TEST_F(SamplingCli, QmcWritesTheTreeOfItsQuartets) {
  const std::string quartets = write("q.txt",
                                     "# ab|cd per line\n"
                                     "A B C D\nA B C E 0.5\nA B D E\n\nA C D E 2\nB C D E\n");
  const RunResult r = run_procspace("qmc --quartets " + quartets + " --out " + path("t.nwk"));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string newick = slurp(path("t.nwk"));
  EXPECT_TRUE(newick.find("(A,B)") != std::string::npos || newick.find("(B,A)") != std::string::npos)
      << newick;
  EXPECT_TRUE(newick.find("(D,E)") != std::string::npos || newick.find("(E,D)") != std::string::npos)
      << newick;
  EXPECT_NE(newick.find('C'), std::string::npos);
  EXPECT_EQ(newick.substr(newick.size() - 2), ";\n");
}

TEST_F(SamplingCli, QmcNamesTheMalformedLine) {
  const std::string quartets = write("bad.txt", "A B C D\nA B C E\nA B D\n");
  const RunResult r = run_procspace("qmc --quartets " + quartets + " --out " + path("t.nwk"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.txt:3:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("t.nwk")));
  const RunResult weight =
      run_procspace("qmc --quartets " + write("w.txt", "A B C D -1\n") + " --out " + path("t.nwk"));
  EXPECT_EQ(weight.code, 2);
  EXPECT_NE(weight.output.find("w.txt:1:"), std::string::npos) << weight.output;
  EXPECT_NE(weight.output.find("weight"), std::string::npos) << weight.output;
}

// A tiny containers run end to end: sample -> dataset folder -> ctree-plot PNG.
TEST_F(SamplingCli, SampleWritesADatasetAndCtreePlotDrawsIt) {
  const std::string dataset = path("ds");
  const RunResult r = run_procspace("sample containers --target 6 --max-iter 3 --seed 5 --out " + dataset);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("iteration 1: pool 12"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(fs::path(dataset) / "manifest.json"));
  EXPECT_TRUE(fs::exists(fs::path(dataset) / "params.npy"));
  EXPECT_TRUE(fs::exists(fs::path(dataset) / "features.npy"));
  const nlohmann::json manifest = nlohmann::json::parse(slurp(fs::path(dataset) / "manifest.json"));
  EXPECT_EQ(manifest.at("model"), "containers");
  EXPECT_EQ(manifest.at("selected_leaves").size(), 6u);
  EXPECT_GE(manifest.at("energies").size(), 1u);
  EXPECT_LE(manifest.at("energies").size(), 3u);
  EXPECT_FALSE(manifest.at("ctree").get<std::string>().empty());

  const RunResult plot = run_procspace("ctree-plot " + dataset + " --out " + path("c.png"));
  ASSERT_EQ(plot.code, 0) << plot.output;
  const std::string png = slurp(path("c.png"));
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_NE(plot.output.find("6 selected, 9 thumbnails"), std::string::npos)
      << plot.output;  // 6 kept + 3 new

  // A damaged manifest: the error names the field.
  nlohmann::json broken = manifest;
  broken["ctree"] = "((0,1),2";
  std::ofstream(fs::path(dataset) / "manifest.json") << broken.dump();
  const RunResult bad = run_procspace("ctree-plot " + dataset + " --out " + path("d.png"));
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("'ctree'"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(path("d.png")));
}

TEST_F(SamplingCli, SampleRejectsBadOptionsNamingThem) {
  const RunResult target = run_procspace("sample containers --target 2 --out " + path("ds"));
  EXPECT_EQ(target.code, 2) << target.output;
  EXPECT_NE(target.output.find("target"), std::string::npos) << target.output;
  const RunResult w = run_procspace("sample containers --target 8 --w 1.5 --out " + path("ds"));
  EXPECT_EQ(w.code, 2) << w.output;
  EXPECT_NE(w.output.find("--w: '1.5'"), std::string::npos) << w.output;
  const RunResult model = run_procspace("sample teapots --target 8 --out " + path("ds"));
  EXPECT_NE(model.code, 0);
  EXPECT_NE(model.output.find("teapots"), std::string::npos) << model.output;
  EXPECT_FALSE(fs::exists(path("ds")));
  const RunResult missing = run_procspace("ctree-plot " + path("nothing") + " --out " + path("c.png"));
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_NE(missing.output.find("nothing"), std::string::npos) << missing.output;
  const RunResult no_store =
      run_procspace("sample containers --target 8 --kde-fraction 0.5 --out " + path("ds"));
  EXPECT_EQ(no_store.code, 2) << no_store.output;
  EXPECT_NE(no_store.output.find("--kde-landmarks"), std::string::npos) << no_store.output;
  EXPECT_FALSE(fs::exists(path("ds")));
}

// Issue 12: the pool's prior and its share of landmark-KDE draws are recorded, and ctree-plot redraws them.
TEST_F(SamplingCli, SampleDrawsPartOfThePoolFromTheLandmarkKde) {
  const std::string store = path("landmarks.sqlite"), dataset = path("kde");
  ASSERT_EQ(run_procspace("map containers --landmarks " + store + " --out " + path("map.png")).code, 0);
  const RunResult r = run_procspace("sample containers --target 6 --max-iter 2 --kde-landmarks " + store +
                                    " --kde-fraction 0.5 --out " + dataset);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("design prior, 50% KDE draws"), std::string::npos) << r.output;
  const nlohmann::json pool = nlohmann::json::parse(slurp(fs::path(dataset) / "manifest.json")).at("pool");
  EXPECT_EQ(pool.at("prior"), "design");
  EXPECT_DOUBLE_EQ(pool.at("kde_fraction").get<double>(), 0.5);
  EXPECT_EQ(pool.at("kde_landmarks"), store);
  const RunResult plot = run_procspace("ctree-plot " + dataset + " --thumbnails 3 --out " + path("k.png"));
  EXPECT_EQ(plot.code, 0) << plot.output;
  const RunResult uniform =
      run_procspace("sample containers --target 6 --max-iter 1 --prior uniform --out " + path("u"));
  ASSERT_EQ(uniform.code, 0) << uniform.output;
  EXPECT_EQ(nlohmann::json::parse(slurp(fs::path(path("u")) / "manifest.json")).at("pool").at("prior"),
            "uniform");
}

}  // namespace
