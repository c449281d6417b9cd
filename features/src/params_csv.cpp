#include "procspace/features/params_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"

namespace procspace {
namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::vector<std::string> split_line(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

std::vector<Params> parse_params_csv(const ProceduralModel& m, const std::string& text,
                                     const std::string& source) {
  const ParamSpec& spec = m.spec();
  std::stringstream in(text);
  std::string line;
  size_t line_number = 0;
  auto next_line = [&]() {
    while (std::getline(in, line)) {
      ++line_number;
      if (!trim(line).empty()) return true;
    }
    return false;
  };
  if (!next_line())
    throw FormatError(fmt::format("'{}' is empty: expected a header of parameter names", source));
  const std::vector<std::string> header = split_line(line);
  std::vector<size_t> columns;
  for (size_t c = 0; c < header.size(); ++c) {
    const std::string& name = header[c];
    if (name.empty())
      throw FormatError(fmt::format("'{}' header, column {}: empty column name", source, c + 1));
    const auto index = spec.find(name);
    if (!index)
      throw ParamError(
          fmt::format("'{}' header, column {}: unknown {} parameter '{}'", source, c + 1, m.name(), name));
    if (std::find(columns.begin(), columns.end(), *index) != columns.end())
      throw FormatError(
          fmt::format("'{}' header, column {}: parameter '{}' appears twice", source, c + 1, name));
    columns.push_back(*index);
  }
  std::vector<Params> rows;
  while (next_line()) {
    const std::string where = fmt::format("'{}' row {} (line {})", source, rows.size() + 1, line_number);
    const std::vector<std::string> cells = split_line(line);
    if (cells.size() != header.size())
      throw FormatError(
          fmt::format("{} has {} values, the header has {}", where, cells.size(), header.size()));
    Params raw = spec.defaults();
    for (size_t c = 0; c < cells.size(); ++c) {
      const std::string& cell = cells[c];
      double value = 0.0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (cell.empty() || ec != std::errc() || end != cell.data() + cell.size() || !std::isfinite(value))
        throw FormatError(fmt::format("{}, column {}: '{}' is not a finite number for '{}'", where, c + 1,
                                      cell, header[c]));
      const Param& p = spec[columns[c]];
      if (value < p.min || value > p.max)
        throw ParamError(fmt::format("{}, column {}: '{}' = {} is outside [{}, {}]", where, c + 1, header[c],
                                     value, p.min, p.max));
      raw[columns[c]] = value;
    }
    rows.push_back(std::move(raw));
  }
  if (rows.empty()) throw FormatError(fmt::format("'{}' has a header but no shapes", source));
  return rows;
}

std::vector<Params> read_params_csv(const ProceduralModel& m, const std::string& path) {
  return parse_params_csv(m, read_file(path), path);
}

}  // namespace procspace
