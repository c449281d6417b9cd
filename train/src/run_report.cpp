#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>
#include <tuple>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"
#include "procspace/train/bundle.hpp"
#include "procspace/train/plot.hpp"
#include "procspace/train/report.hpp"

namespace procspace::train {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<std::string> kModes{"features", "params", "both", "none"};  // Table 1's rows

// Runs `read` on the parsed file; a JSON error (missing key, wrong type) becomes a FormatError naming it.
template <class F>
auto reading(const fs::path& file, F read) {
  try {
    return read(parse_json(read_file(file.string()), file.string()));
  } catch (const json::exception& e) {
    throw FormatError(fmt::format("{}: {}", file.string(), e.what()));
  }
}

std::string fixed(double v, int digits = 3) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "-";
}

std::string duration(double seconds) {
  const int s = int(seconds + 0.5);
  return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
}

// A stage key is "its options; input: its key; ...": the stage's own options come first.
std::string own_options(const std::string& key) {
  return key.substr(0, key.find("; "));
}

std::string option(const std::string& options, const std::string& name) {
  const std::string tag = name + "=";
  for (size_t at = options.find(tag); at != std::string::npos; at = options.find(tag, at + 1))
    if (at == 0 || options[at - 1] == ' ')
      return options.substr(at + tag.size(), options.find(' ', at) - at - tag.size());
  return "";
}

double sample_sd(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  double mean = 0, sum = 0;
  for (double x : v) mean += x / double(v.size());
  for (double x : v) sum += (x - mean) * (x - mean);
  return std::sqrt(sum / double(v.size() - 1));
}

struct Section {
  std::string id, title, html;
};

// The page being built: sections in order, figures written beside it.
struct RunReport {
  fs::path dir;
  std::string model;
  std::vector<Section> sections;
  std::vector<std::string> missing;

  void figure(Section& s, const Figure& f, const std::string& name, const std::string& caption) {
    write_figure(f, (dir / name).string());
    s.html += html_figure(name, caption, true);
  }
  // An image the pipeline drew (shapes), when it is there.
  void image(Section& s, const std::string& name, const std::string& caption) {
    if (!fs::exists(dir / name)) return missing.push_back(name);
    s.html += html_figure(name, caption, false);
  }
};

void stages_section(RunReport& r, const json& stages) {
  Section s{"stages", "Stages", ""};
  std::vector<std::vector<std::string>> rows;
  double total = 0.0;
  for (const char* name : {"dataset", "c-search", "bundle", "baseline", "cv", "eval", "grids"}) {
    // Runs from before the c search was a stage of its own did it in their bundle stage.
    if (name == std::string("c-search") && !stages.contains(name)) continue;
    if (!stages.contains(name)) {
      rows.push_back({name, "not run", "", "", ""});
      continue;
    }
    const json& st = stages.at(name);
    const double seconds = st.value("seconds", 0.0);
    total += seconds;
    rows.push_back(
        {name, "done", own_options(st.value("key", "")), duration(seconds), st.value("summary", "")});
  }
  // The stages' own times: some run at once (bundle, baseline and cv), so their sum is more than the wall.
  rows.push_back({"sum", "", "", duration(total), "stages that run at once overlap"});
  s.html = html_table({"stage", "state", "options", "time (h:mm:ss)", "summary"}, rows);
  r.sections.push_back(std::move(s));
}

void training_section(RunReport& r) {
  Section s{"training", "Training (eq. 5-6)", ""};
  for (const auto& [folder, png, who] :
       {std::tuple{"bundle", "loss.png", "ours (params + features)"},
        std::tuple{"baseline", "baseline-loss.png", "baseline (params only)"}}) {
    if (!fs::exists(r.dir / folder / "manifest.json")) {
      r.missing.push_back(std::string(folder) + "/");
      continue;
    }
    const Bundle b = read_bundle((r.dir / folder).string());
    if (r.model.empty()) r.model = b.model;
    s.html += fmt::format(
        "<p>{}: {}-{}-{}-{} network, c = {}, denoising {}, noise fraction {}, {} history epochs.</p>\n",
        html_escape(who), b.architecture.input_dim(), b.architecture.h1, b.architecture.h2,
        b.architecture.code, fixed(b.c, 3), html_escape(to_string(b.denoise)), fixed(b.noise_fraction, 2),
        b.history.size());
    if (!b.history.empty())
      r.figure(s, loss_figure(b, fmt::format("training loss, {}", who)), png,
               fmt::format("Training loss of {}; the weights kept are those of the last epoch.", who));
    if (folder == std::string("bundle") && !b.c_search.empty())
      r.figure(s, c_search_figure(b.c_search, b.c, paper_c(b.model)), "c-search.png",
               "The c search: held-out objective per candidate c, the chosen c and the paper's.");
  }
  r.sections.push_back(std::move(s));
}

void cv_section(RunReport& r) {
  const fs::path file = r.dir / "cv.json";
  if (!fs::exists(file)) return r.missing.push_back("cv.json");
  Section s{"cv", "Table 1: denoising modes, cross-validated", ""};
  const std::vector<double> paper = paper_table1(r.model);
  reading(file, [&](const json& j) {
    Series ours{j.contains("fold_e_total") ? "ours, ±1 sd of folds" : "ours", {}, {}, palette(0)};
    std::vector<std::vector<std::string>> rows;
    for (size_t m = 0; m < kModes.size(); ++m) {
      const std::string& mode = kModes[m];
      const double normalized = j.at("normalized").at(mode).get<double>();
      double sd = kNaN;
      if (j.contains("fold_e_total")) {  // each fold's error over that fold's params-denoising error
        const auto folds = j.at("fold_e_total").at(mode).get<std::vector<double>>(),
                   reference = j.at("fold_e_total").at("params").get<std::vector<double>>();
        if (folds.size() != reference.size())
          throw FormatError(fmt::format("{}: fold_e_total.{} has {} folds, params {}", file.string(), mode,
                                        folds.size(), reference.size()));
        std::vector<double> ratios;
        for (size_t k = 0; k < folds.size(); ++k) ratios.push_back(folds[k] / reference[k]);
        sd = sample_sd(ratios);
      }
      ours.y.push_back(normalized), ours.error.push_back(sd);
      const json& raw = j.at("raw").at(mode);
      rows.push_back({mode, fixed(normalized), fixed(sd), fixed(raw.at("e_total").get<double>(), 2),
                      fixed(raw.at("param_mse").get<double>(), 4),
                      fixed(raw.at("feature_mse").get<double>(), 4), fixed(paper[m], 2)});
    }
    Figure f;
    f.title = fmt::format("Table 1: {}-fold cross-validation", j.at("folds").get<int>());
    f.x_label = "denoising (masking noise on)";
    f.y_label = "held-out error / params-denoising error";
    f.categories = kModes;
    f.series.push_back(std::move(ours));
    if (std::isfinite(paper[0])) f.series.push_back({"paper, Table 1", {}, paper, {150, 150, 150}});
    f.references.push_back({1.0, false, "params denoising (= 1)"});
    r.figure(s, f, "cv.png", "Reconstruction error (eq. 6) on the held-out fold per denoising mode.");
    s.html += html_table(
        {"denoising", "normalized", "sd over folds", "e_total", "param MSE", "feature MSE", "paper"}, rows);
  });
  r.sections.push_back(std::move(s));
}

void eval_section(RunReport& r) {
  const fs::path file = r.dir / "eval.json";
  if (!fs::exists(file)) return r.missing.push_back("eval.json");
  Section dn{"dn", "Figure 6: cumulative dissimilarity D_N (eq. 7)", ""};
  Section reach{"reach", "Latent-space reach per preset", ""};
  reading(file, [&](const json& j) {
    Series raw{"D_N = D / D_baseline", {}, {}, palette(0)}, equal{"D_N at equal variety", {}, {}, palette(1)};
    std::vector<std::vector<std::string>> rows;
    for (const json& row : j.at("densities")) {
      const double density = row.at("density").get<double>();
      raw.x.push_back(density), raw.y.push_back(row.at("D_N").get<double>());
      equal.x.push_back(density), equal.y.push_back(row.at("D_N_relative").get<double>());
      rows.push_back({fmt::format("{}", row.at("density").get<int>()),
                      fmt::format("{}", row.at("samples").get<int>()), fixed(row.at("D").get<double>()),
                      fixed(row.at("D_baseline").get<double>()), fixed(row.at("D_N").get<double>()),
                      fixed(row.at("spread").get<double>()), fixed(row.at("spread_baseline").get<double>()),
                      fixed(row.at("D_N_relative").get<double>())});
    }
    if (!raw.x.empty()) {
      Figure f = line_figure("Figure 6: D_N against sampling density", "grid points per latent axis",
                             "D_N (ours / baseline)", {raw, equal});
      f.references.push_back({1.0, false, "D_N = 1 (as the baseline)"});
      r.figure(dn, f, "dn.png", "D_N below 1: neighbouring shapes in our latent space are more alike.");
      dn.html += html_table({"density", "shapes", "D", "D baseline", "D_N", "spread", "spread baseline",
                             "D_N at equal variety"},
                            rows);
    }
    const json& q = j.at("latent_quality");
    Figure f;
    f.y_label = "reach (lower: nearer)";
    f.title = "preset reach, 1 = median distance to uniform shapes";
    std::vector<std::vector<std::string>> summary;
    Series uniform{"uniform random shapes", {}, {}, {150, 150, 150}};
    for (const auto& [name, colour] : {std::pair{"ours", palette(0)}, std::pair{"baseline", palette(1)}}) {
      if (!q.contains(name)) continue;
      Series s{fmt::format("{} latent grid", name), {}, {}, colour};
      std::vector<std::string> presets;
      for (const json& p : q.at(name).at("presets")) {
        presets.push_back(p.at("preset").get<std::string>());
        s.y.push_back(p.at("reach").get<double>());
        if (uniform.y.size() < presets.size()) uniform.y.push_back(p.at("uniform_reach").get<double>());
      }
      if (f.categories.empty()) f.categories = presets;
      if (presets != f.categories)
        throw FormatError(fmt::format("{}: latent_quality.{} has other presets", file.string(), name));
      f.series.push_back(std::move(s));
      const json& b = q.at(name);
      summary.push_back(
          {name, fixed(b.at("mean_round_trip").get<double>()), fixed(b.at("max_round_trip").get<double>()),
           fixed(b.at("mean_reach").get<double>()), fixed(b.at("max_reach").get<double>()),
           fixed(b.at("mean_uniform_reach").get<double>()), fixed(b.at("variety_ratio").get<double>())});
    }
    if (!f.series.empty()) {
      f.series.push_back(std::move(uniform));
      f.width = 1100, f.height = 620;
      r.figure(
          reach, f, "reach-presets.png",
          fmt::format("Per preset, the distance to the nearest shape of a {}^3 latent grid (lower: the space "
                      "reaches the preset), in units of the median distance to uniform shapes.",
                      q.value("grid", 0)));
      reach.html += html_table({"bundle", "mean round trip", "max round trip", "mean reach", "max reach",
                                "mean uniform reach", "variety (grid / prior)"},
                               summary);
    }
  });
  r.image(reach, "reach.png",
          "Per preset: the preset, its round trip, its nearest grid shape (ours above the baseline).");
  r.sections.push_back(std::move(dn));
  r.sections.push_back(std::move(reach));
}

void grids_section(RunReport& r) {
  Section s{"grids", "Figures 9-10: latent slice and line", ""};
  r.image(s, "grid-slice.png",
          "A slice of the latent box over axes z0 and z1 (ours left, the baseline right).");
  r.image(s, "grid-line.png", "Shapes along a line through the latent box (ours above the baseline).");
  r.image(s, "ctree.png", "The C-tree of the dataset (Figure 4), selected samples marked.");
  r.sections.push_back(std::move(s));
}

std::string files_section(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp") != std::string::npos || name == "report.html") continue;
    names.push_back(e.is_directory() ? name + "/" : name);
  }
  std::sort(names.begin(), names.end());
  std::string html = "<ul class=\"files\">\n";
  for (const std::string& n : names)
    html += fmt::format("<li><a href=\"{0}\">{0}</a></li>\n", html_escape(n));
  return html + "</ul>\n";
}

// The paper's values for its two data sets (Yumer et al. 2015: c in footnote 1, Table 1).
struct PaperNumbers {
  std::string_view model;
  double c;
  std::array<double, 4> table1;  // features, params, both, none
};
constexpr PaperNumbers kPaper[] = {{"containers", 3.1, {0.83, 1.00, 0.94, kNaN}},
                                   {"trees", 2.7, {0.81, 1.00, 0.91, kNaN}}};
const PaperNumbers* paper(const std::string& model) {
  for (const PaperNumbers& p : kPaper)
    if (p.model == model) return &p;
  return nullptr;
}

}  // namespace

double paper_c(const std::string& model) {
  const PaperNumbers* p = paper(model);
  return p ? p->c : kNaN;
}

std::vector<double> paper_table1(const std::string& model) {
  const PaperNumbers* p = paper(model);
  return p ? std::vector<double>(p->table1.begin(), p->table1.end()) : std::vector<double>(4, kNaN);
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string html_page(const std::string& title, const std::string& body) {
  return fmt::format(R"(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{0}</title>
<style>
body {{ font-family: "DejaVu Sans", sans-serif; max-width: 1120px; margin: 2em auto; padding: 0 1em; color: #222; }}
h1 {{ font-size: 1.6em; }} h2 {{ font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }}
table {{ border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }}
th {{ background: #f2f2f2; }}
figure {{ margin: 1em 0; }} figure img {{ max-width: 100%; border: 1px solid #eee; }}
figcaption {{ font-size: 0.9em; color: #444; }}
ul.files {{ columns: 3; font-size: 0.9em; }}
</style>
</head>
<body>
<h1>{0}</h1>
{1}</body>
</html>
)",
                     html_escape(title), body);
}

std::string html_figure(const std::string& png_name, const std::string& caption, bool plotted) {
  const std::string stem = fs::path(png_name).replace_extension().string();
  std::string links;
  for (const char* ext : {".svg", ".csv"})
    if (plotted) links += fmt::format(" <a href=\"{}{}\">{}</a>", html_escape(stem), ext, ext + 1);
  return fmt::format(
      "<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\"></a>\n<figcaption>{1}{2}</figcaption></figure>\n",
      html_escape(png_name), html_escape(caption), links);
}

std::string html_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows) {
  std::string html = "<table>\n<tr>";
  for (const std::string& h : header) html += "<th>" + html_escape(h) + "</th>";
  html += "</tr>\n";
  for (const auto& row : rows) {
    html += "<tr>";
    for (const std::string& cell : row) html += "<td>" + html_escape(cell) + "</td>";
    html += "</tr>\n";
  }
  return html + "</table>\n";
}

std::string write_run_report(const std::string& run_dir) {
  RunReport r;
  r.dir = run_dir;
  const fs::path state = r.dir / "pipeline.json";
  if (!fs::exists(state))
    throw IoError(fmt::format("'{}' holds no pipeline.json: not a pipeline run", run_dir));
  const json stages = reading(state, [](const json& j) { return j.at("stages"); });
  if (stages.contains("dataset"))
    r.model = option(own_options(stages.at("dataset").value("key", "")), "model");
  stages_section(r, stages);
  training_section(r);
  cv_section(r);
  eval_section(r);
  grids_section(r);
  std::string body = fmt::format(
      "<p>Run <code>{}</code>, model <b>{}</b>. Figures are PNG with SVG and the "
      "plotted data (CSV) beside them; redraw with <code>procspace report {}</code>.</p>\n",
      html_escape(fs::absolute(r.dir).lexically_normal().string()),
      html_escape(r.model.empty() ? "?" : r.model), html_escape(run_dir));
  body += "<ul>\n";
  for (const Section& s : r.sections)
    body += fmt::format("<li><a href=\"#{}\">{}</a></li>\n", s.id, html_escape(s.title));
  body += "<li><a href=\"#files\">Files</a></li>\n</ul>\n";
  for (const Section& s : r.sections)
    body += fmt::format("<h2 id=\"{}\">{}</h2>\n{}", s.id, html_escape(s.title), s.html);
  if (!r.missing.empty())
    body += fmt::format("<p>Not in this run (yet): {}.</p>\n",
                        html_escape(fmt::format("{}", fmt::join(r.missing, ", "))));
  body += "<h2 id=\"files\">Files</h2>\n" + files_section(r.dir);
  const std::string page = (r.dir / "report.html").string();
  write_file_atomically(
      page, html_page(fmt::format("ProcSpace run: {}", r.model.empty() ? run_dir : r.model), body));
  return page;
}

}  // namespace procspace::train
