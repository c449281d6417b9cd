// One HTML page per run (issue 18): the options, summary and time of every pipeline stage, every table and
// figure, links to the files. Figures are redrawn from the run's JSON files; the page needs no network.
#pragma once
#include <string>
#include <vector>

namespace procspace::train {

// Reads RUN_DIR/pipeline.json and what the run holds of bundle/, baseline/, cv.json and eval.json; writes
// the figures loss, baseline-loss, c-search, cv, dn and reach-presets (.png, .svg, .csv each) and
// RUN_DIR/report.html, every file atomically. A stage output that is not there yet is named missing on the
// page. Returns the page's path. Throws IoError when RUN_DIR has no pipeline.json, FormatError (naming the
// file) for a file that does not read as what it should be.
std::string write_run_report(const std::string& run_dir);

// The paper's values the figures draw as references (Yumer et al. 2015): c (footnote 1) and Table 1
// (features, params, both; none was not reported: NaN), for "containers" and "trees"; NaN elsewhere.
double paper_c(const std::string& model);
std::vector<double> paper_table1(const std::string& model);

// Pieces of the report pages (also the study report's): HTML text escaping, a whole page with the project's
// style sheet, a figure (the PNG, and when `plotted` links to the SVG and CSV beside it) and a table.
std::string html_escape(const std::string& text);
std::string html_page(const std::string& title, const std::string& body);
std::string html_figure(const std::string& png_name, const std::string& caption, bool plotted);
std::string html_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows);

}  // namespace procspace::train
