#include "procspace/train/plot.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/random_bundle.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/train/bundle.hpp"
#include "procspace/train/report.hpp"

namespace procspace::train {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kTolerance = 1e-12;  // CSV numbers are written to read back exactly

// A figure's CSV: series label -> rows of (x, y, error) as text.
std::map<std::string, std::vector<std::array<std::string, 3>>> read_csv(const std::string& path) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "series,x,y,error") << path;
  std::map<std::string, std::vector<std::array<std::string, 3>>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"')
        quoted = !quoted;
      else if (c == ',' && !quoted)
        cells.push_back(cell), cell.clear();
      else
        cell += c;
    }
    cells.push_back(cell);
    EXPECT_EQ(cells.size(), 4u) << line;
    if (cells.size() == 4) out[cells[0]].push_back({cells[1], cells[2], cells[3]});
  }
  return out;
}

double number(const std::string& s) {
  return s.empty() ? std::nan("") : std::stod(s);
}

TEST(Plot, CsvHoldsTheSeriesExactly) {
  Figure f =
      line_figure("t", "x (s)", "y (m)", {{"a, quoted", {1, 2, 3}, {0.1, 1.0 / 3.0, 2e-7}, palette(0)}});
  f.series[0].error = {0.01, 0.02, 0.03};
  const std::string csv = figure_csv(f);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "series,x,y,error");
  const fs::path dir = fs::temp_directory_path() / fmt::format("procspace_plot_{}", ::getpid());
  fs::create_directories(dir);
  write_figure(f, (dir / "f.png").string());
  EXPECT_TRUE(fs::exists(dir / "f.svg"));
  EXPECT_NE(read_file((dir / "f.svg").string()).find("<svg"), std::string::npos);
  const auto rows = read_csv((dir / "f.csv").string()).at("a, quoted");
  ASSERT_EQ(rows.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(number(rows[i][0]), f.series[0].x[i]);
    EXPECT_EQ(number(rows[i][1]), f.series[0].y[i]);
    EXPECT_EQ(number(rows[i][2]), f.series[0].error[i]);
  }
  const Image png = read_png((dir / "f.png").string());
  EXPECT_EQ(png.width, f.width);
  EXPECT_EQ(png.height, f.height);
  EXPECT_THROW(write_figure(f, (dir / "f.jpg").string()), Error);
  fs::remove_all(dir);
}

TEST(Plot, RendersTheSeriesColour) {
  Series s{"loss", {1, 2, 3, 4}, {1.0, 0.5, 0.25, 0.2}, {200, 40, 40}};
  const Image im = plot_lines({s}, {320, 200, false, true, "test"});
  EXPECT_EQ(im.width, 320);
  EXPECT_EQ(im.height, 200);
  int red = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) red += im.at(x, y, 0) == 200 && im.at(x, y, 1) == 40;
  EXPECT_GT(red, 20);
}

TEST(Plot, ValidateNamesWhatIsWrong) {
  EXPECT_THROW(plot_lines({Series{"bad", {1}, {-1.0}}}, {320, 200, false, true, ""}), Error);  // log of < 0
  EXPECT_THROW(plot_lines({Series{"bad", {1, 2}, {1.0}}}), Error);                             // sizes
  Figure bars;
  bars.categories = {"a", "b"};
  bars.series.push_back({"s", {}, {1.0}});
  EXPECT_THROW(bars.validate(), Error);  // one value for two categories
  bars.series[0].y = {1.0, 2.0};
  EXPECT_NO_THROW(bars.validate());
  bars.log_y = true;
  EXPECT_THROW(bars.validate(), Error);
  bars.log_y = false;
  bars.series[0].error = {1.0};
  EXPECT_THROW(bars.validate(), Error);
  bars.width = 10;
  EXPECT_THROW(bars.validate(), Error);
}

// A pipeline run's JSON files (a params-only bundle with a history and a c search stands in for both).
struct FakeRun {
  fs::path dir = fs::temp_directory_path() / fmt::format("procspace_run_report_{}", ::getpid());
  Bundle bundle;
  json cv, eval;

  FakeRun() {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const ParamSpec& spec = model("containers").spec();
    bundle.model = "containers", bundle.spec_hash = spec.hash(), bundle.inputs = InputMode::kParams;
    bundle.architecture = Architecture::from_input(int(spec.size()), 0, 3);
    procspace::testing::fill_random_weights(bundle, 5);
    bundle.history.clear();
    for (const char* stage : {"layer1", "finetune"})
      for (int e = 1; e <= 5; ++e) bundle.history.push_back({stage, e, 1.0 / e + 0.1, 1.2 / e + 0.15});
    bundle.c = 2.83;
    bundle.c_search = {{1, 1.336}, {2, 1.33}, {4, 1.305}, {2.83, 1.297}};
    write_bundle(bundle, (dir / "bundle").string());
    write_bundle(bundle, (dir / "baseline").string());
    cv = {{"folds", 3},
          {"normalized", {{"features", 0.97}, {"params", 1.0}, {"both", 0.99}, {"none", 1.02}}},
          {"raw", json::object()},
          {"fold_e_total",
           {{"features", {1.0, 2.0, 3.0}},
            {"params", {1.1, 2.0, 2.9}},
            {"both", {1, 2, 3}},
            {"none", {1, 2, 3}}}}};
    for (const char* mode : {"features", "params", "both", "none"})
      cv["raw"][mode] = {{"e_total", 10.0}, {"param_mse", 0.5}, {"feature_mse", 0.25}};
    json densities = json::array();
    for (int d : {3, 4, 5})
      densities.push_back({{"density", d},
                           {"samples", d * d * d},
                           {"D", 1.0 * d},
                           {"D_baseline", 0.9 * d},
                           {"D_N", 1 + d / 10.0},
                           {"spread", 0.2},
                           {"spread_baseline", 0.21},
                           {"D_N_relative", 1 - d / 37.0}});
    json presets = json::array();
    for (const char* name : {"vase", "bowl"})
      presets.push_back({{"preset", name}, {"reach", 0.1 + presets.size() * 0.05}, {"uniform_reach", 0.4}});
    json quality = {{"presets", presets},   {"mean_round_trip", 0.2}, {"max_round_trip", 0.4},
                    {"mean_reach", 0.15},   {"max_reach", 0.3},       {"mean_uniform_reach", 0.4},
                    {"variety_ratio", 1.05}};
    eval = {{"densities", densities},
            {"latent_quality", {{"grid", 4}, {"ours", quality}, {"baseline", quality}}}};
    eval["latent_quality"]["baseline"]["presets"][0]["reach"] = 0.33;
    write_file_atomically((dir / "cv.json").string(), cv.dump());
    write_file_atomically((dir / "eval.json").string(), eval.dump());
    const json stages = {
        {"dataset", {{"key", "model=containers target=8"}, {"seconds", 1.5}, {"summary", "8 rows"}}},
        {"bundle",
         {{"key", "epochs=5; dataset: model=containers"}, {"seconds", 2.0}, {"summary", "c = 2.83"}}}};
    write_file_atomically((dir / "pipeline.json").string(), json{{"stages", stages}}.dump());
    write_png(Image(64, 32, 3, 128), (dir / "grid-slice.png").string());
  }
  ~FakeRun() { fs::remove_all(dir); }
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

// Every figure's CSV holds the numbers of the JSON file it was drawn from.
TEST(RunReport, FigureDataEqualsTheRunsJson) {
  const FakeRun run;
  const std::string page = write_run_report(run.dir.string());
  EXPECT_EQ(page, run.path("report.html"));

  const auto loss = read_csv(run.path("loss.csv"));
  ASSERT_TRUE(loss.count("finetune train"));
  ASSERT_TRUE(loss.count("finetune validation"));
  for (size_t i = 0; i < 5; ++i) {
    const HistoryEntry& h = run.bundle.history[5 + i];
    EXPECT_EQ(number(loss.at("finetune train")[i][0]), 5 + h.epoch);  // after layer1's 5 epochs
    EXPECT_NEAR(number(loss.at("finetune train")[i][1]), h.train_loss, kTolerance);
    EXPECT_NEAR(number(loss.at("finetune validation")[i][1]), h.validation_loss, kTolerance);
  }
  EXPECT_EQ(number(loss.at("kept weights (epoch 10)")[0][0]), 10);

  const auto c = read_csv(run.path("c-search.csv")).at("objective per candidate c");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(number(c[2][0]), 2.83);  // sorted by c
  EXPECT_NEAR(number(c[2][1]), 1.297, kTolerance);

  const auto cv = read_csv(run.path("cv.csv"));
  const auto& ours = cv.at("ours, ±1 sd of folds");
  const auto& paper = cv.at("paper, Table 1");
  const std::vector<std::string> modes{"features", "params", "both", "none"};
  ASSERT_EQ(ours.size(), 4u);
  for (size_t m = 0; m < 4; ++m) {
    EXPECT_EQ(ours[m][0], modes[m]);
    EXPECT_NEAR(number(ours[m][1]), run.cv["normalized"][modes[m]].get<double>(), kTolerance);
    if (m < 3) {
      EXPECT_NEAR(number(paper[m][1]), paper_table1("containers")[m], kTolerance) << modes[m];
    }
  }
  // features: folds 1/1.1, 2/2, 3/2.9; their sample sd.
  const std::vector<double> r{1 / 1.1, 1.0, 3 / 2.9};
  const double mean = (r[0] + r[1] + r[2]) / 3;
  const double sd = std::sqrt(
      ((r[0] - mean) * (r[0] - mean) + (r[1] - mean) * (r[1] - mean) + (r[2] - mean) * (r[2] - mean)) / 2);
  EXPECT_NEAR(number(ours[0][2]), sd, 1e-12);
  EXPECT_TRUE(paper[3][1].empty());  // "none": not in the paper

  const auto dn = read_csv(run.path("dn.csv"));
  for (size_t i = 0; i < 3; ++i) {
    const json& row = run.eval["densities"][i];
    EXPECT_EQ(number(dn.at("D_N = D / D_baseline")[i][0]), row["density"].get<double>());
    EXPECT_NEAR(number(dn.at("D_N = D / D_baseline")[i][1]), row["D_N"].get<double>(), kTolerance);
    EXPECT_NEAR(number(dn.at("D_N at equal variety")[i][1]), row["D_N_relative"].get<double>(), kTolerance);
  }

  const auto reach = read_csv(run.path("reach-presets.csv"));
  for (size_t i = 0; i < 2; ++i)
    for (const char* who : {"ours", "baseline"}) {
      const json& p = run.eval["latent_quality"][who]["presets"][i];
      const auto& row = reach.at(fmt::format("{} latent grid", who))[i];
      EXPECT_EQ(row[0], p["preset"].get<std::string>());
      EXPECT_NEAR(number(row[1]), p["reach"].get<double>(), kTolerance);
    }

  const std::string html = read_file(page);
  for (const char* image : {"loss.png", "baseline-loss.png", "c-search.png", "cv.png", "dn.png",
                            "reach-presets.png", "grid-slice.png"})
    EXPECT_NE(html.find(fmt::format("<img src=\"{}\"", image)), std::string::npos) << image;
  EXPECT_NE(html.find("epochs=5"), std::string::npos);       // the bundle stage's own options
  EXPECT_NE(html.find("grid-line.png"), std::string::npos);  // named as missing
}

TEST(RunReport, BadInputNamesTheFile) {
  const FakeRun run;
  write_file_atomically(run.path("cv.json"), R"({"folds": 3})");
  try {
    write_run_report(run.dir.string());
    ADD_FAILURE() << "no error";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("cv.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_run_report((run.dir / "bundle").string()), IoError);  // no pipeline.json
}

// The page renders in a browser with every image loaded (headless Chromium).
TEST(RunReport, RendersInChromiumWithEveryImage) {
  std::string chromium;
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"})
    if (std::system(fmt::format("command -v {} >/dev/null 2>&1", name).c_str()) == 0) {
      chromium = name;
      break;
    }
  if (chromium.empty()) GTEST_SKIP() << "no chromium on PATH (scripts/setup installs Debian's chromium)";
  const FakeRun run;
  const std::string page = write_run_report(run.dir.string());
  // A copy of the page with a script that writes, once loaded, how many images loaded and how many did not.
  std::string html = read_file(page);
  const std::string script =
      "<script>window.addEventListener('load', () => { const im = [...document.images];"
      " document.body.setAttribute('data-images', im.length);"
      " document.body.setAttribute('data-broken', im.filter(i => !i.complete || i.naturalWidth === "
      "0).length);"
      " });</script>";
  html.insert(html.find("</body>"), script);
  write_file_atomically(run.path("check.html"), html);
  const std::string dom = run.path("dom.txt");
  const std::string flags =
      "--headless --no-sandbox --disable-gpu --allow-file-access-from-files "
      "--virtual-time-budget=10000";
  const int rc = std::system(fmt::format("{} {} --dump-dom 'file://{}' > '{}' 2>/dev/null", chromium, flags,
                                         run.path("check.html"), dom)
                                 .c_str());
  ASSERT_EQ(rc, 0);
  const std::string out = read_file(dom);
  const std::string body = out.substr(std::min(out.find("<body"), out.size()), 200);
  size_t images = 0;
  for (size_t at = html.find("<img "); at != std::string::npos; at = html.find("<img ", at + 1)) ++images;
  EXPECT_EQ(images, 7u);
  EXPECT_NE(body.find(fmt::format("data-images=\"{}\"", images)), std::string::npos) << body;
  EXPECT_NE(body.find("data-broken=\"0\""), std::string::npos) << body;
}

}  // namespace
}  // namespace procspace::train
