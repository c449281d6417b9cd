#include "procspace/sampling/quartets.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>
#include <unordered_map>

#include "procspace/models/error.hpp"

namespace procspace {

void Quartet::validate(size_t n_taxa) const {
  const int t[4] = {a, b, c, d};
  for (int i = 0; i < 4; ++i) {
    if (t[i] < 0 || static_cast<size_t>(t[i]) >= n_taxa)
      throw ValidationError(fmt::format("quartet taxon {} is out of range [0, {})", t[i], n_taxa));
    for (int j = 0; j < i; ++j)
      if (t[i] == t[j]) throw ValidationError(fmt::format("quartet repeats taxon {}", t[i]));
  }
  if (!(weight >= 0.0 && weight <= kMaxQuartetWeight))
    throw ValidationError(fmt::format("quartet weight {} is outside [0, {:g}]", weight, kMaxQuartetWeight));
}

Eigen::MatrixXf distance_matrix(size_t n, const DistanceFn& distance) {
  const auto size = static_cast<Eigen::Index>(n);
  Eigen::MatrixXf d = Eigen::MatrixXf::Zero(size, size);
  for (Eigen::Index i = 0; i < size; ++i)
    for (Eigen::Index j = i + 1; j < size; ++j) {
      const double v = distance(static_cast<size_t>(i), static_cast<size_t>(j));
      if (!std::isfinite(v) || v < 0.0)
        throw ValidationError(fmt::format("distance({}, {}) = {} is not a finite number >= 0", i, j, v));
      d(i, j) = d(j, i) = static_cast<float>(v);
    }
  return d;
}

Quartet four_point_quartet(int a, int b, int c, int d, const Eigen::MatrixXf& D) {
  const double s[3] = {double(D(a, b)) + D(c, d), double(D(a, c)) + D(b, d), double(D(a, d)) + D(b, c)};
  const int best = s[0] <= s[1] ? (s[0] <= s[2] ? 0 : 2) : (s[1] <= s[2] ? 1 : 2);
  const double mid = std::min(s[(best + 1) % 3], s[(best + 2) % 3]);
  const double weight = mid > 0.0 ? (mid - s[best]) / mid : 0.0;
  switch (best) {
    case 0:
      return {a, b, c, d, weight};
    case 1:
      return {a, c, b, d, weight};
    default:
      return {a, d, b, c, weight};
  }
}

std::vector<Quartet> all_quartets(const Eigen::MatrixXf& distances) {
  const int n = static_cast<int>(distances.rows());
  std::vector<Quartet> out;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (int c = b + 1; c < n; ++c)
        for (int d = c + 1; d < n; ++d) {
          const Quartet q = four_point_quartet(a, b, c, d, distances);
          if (q.weight > 0.0) out.push_back(q);
        }
  return out;
}

size_t quartet_quota(size_t n, const QuartetSampling& options) {
  if (options.per_taxon > 0) return options.per_taxon;
  if (n < 2) return 0;
  return static_cast<size_t>(std::ceil(options.per_taxon_log2 * std::log2(static_cast<double>(n))));
}

std::vector<Quartet> sample_quartets(const Eigen::MatrixXf& distances, const QuartetSampling& options) {
  const size_t n = static_cast<size_t>(distances.rows());
  if (n < 4) return {};
  const size_t quota = quartet_quota(n, options);
  const double all = double(n) * double(n - 1) * double(n - 2) * double(n - 3) / 24.0;
  if (all <= double(n) * double(quota)) return all_quartets(distances);

  // Per taxon, the other taxa sorted by distance (rank 0 is the taxon itself when distances are distinct).
  std::vector<int> order(n * n);
  for (size_t i = 0; i < n; ++i) {
    int* row = order.data() + i * n;
    std::iota(row, row + n, 0);
    std::swap(row[0], row[i]);
    std::sort(row + 1, row + n, [&](int x, int y) {
      const float dx = distances(Eigen::Index(i), x), dy = distances(Eigen::Index(i), y);
      return dx < dy || (dx == dy && x < y);
    });
  }
  std::mt19937_64 rng(options.seed);
  const double log_range = std::log(double(n - 1));
  const auto log_uniform_rank = [&] {
    const double u = double(rng() >> 11) * 0x1.0p-53;
    return std::min(n - 1, static_cast<size_t>(std::exp(u * log_range)));  // in [1, n-1]
  };
  std::vector<Quartet> out;
  out.reserve(n * quota);
  for (size_t i = 0; i < n; ++i) {
    const int* row = order.data() + i * n;
    for (size_t k = 0; k < quota; ++k) {
      int p[3];
      for (int j = 0; j < 3; ++j) {
        int candidate;
        do {
          candidate = j < options.near_partners ? row[log_uniform_rank()] : row[1 + rng() % (n - 1)];
        } while ((j > 0 && candidate == p[0]) || (j > 1 && candidate == p[1]));
        p[j] = candidate;
      }
      const Quartet q = four_point_quartet(int(i), p[0], p[1], p[2], distances);
      if (q.weight > 0.0) out.push_back(q);
    }
  }
  return out;
}

LabeledQuartets parse_quartets(const std::string& text, const std::string& source) {
  LabeledQuartets out;
  std::unordered_map<std::string, int> index;
  std::istringstream lines(text);
  std::string line;
  for (size_t number = 1; std::getline(lines, line); ++number) {
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream tokens(line);
    std::vector<std::string> t;
    for (std::string token; tokens >> token;) t.push_back(token);
    if (t.empty()) continue;
    const auto fail = [&](const std::string& why) {
      throw FormatError(fmt::format("{}:{}: {}", source, number, why));
    };
    if (t.size() != 4 && t.size() != 5)
      fail(fmt::format("expected 'a b c d [weight]' (4 or 5 fields), got {} fields", t.size()));
    double weight = 1.0;
    if (t.size() == 5) {
      size_t used = 0;
      try {
        weight = std::stod(t[4], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != t[4].size() || !std::isfinite(weight) || weight < 0.0)
        fail(fmt::format("weight '{}' is not a finite number >= 0", t[4]));
      if (weight > kMaxQuartetWeight)
        fail(fmt::format("weight '{}' is above {:g} (weights are relative; huge ones overflow the solver)",
                         t[4], kMaxQuartetWeight));
    }
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < i; ++j)
        if (t[i] == t[j]) fail(fmt::format("label '{}' appears twice in the quartet", t[i]));
    int id[4];
    for (int i = 0; i < 4; ++i) {
      const auto [it, added] = index.try_emplace(t[i], static_cast<int>(out.labels.size()));
      if (added) out.labels.push_back(t[i]);
      id[i] = it->second;
    }
    out.quartets.push_back({id[0], id[1], id[2], id[3], weight});
  }
  if (out.quartets.empty()) throw FormatError(fmt::format("{}: no quartets", source));
  return out;
}

}  // namespace procspace
