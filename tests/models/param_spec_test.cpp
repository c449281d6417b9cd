#include "procspace/models/param_spec.hpp"

#include <gtest/gtest.h>

#include <random>

#include "procspace/models/error.hpp"

namespace procspace {
namespace {

ParamSpec three_params() {
  return ParamSpec({{"body.height", 0.1, 2.0, 1.0, "height"},
                    {"body.width", -1.0, 1.0, 0.0, "width"},
                    {"rod.count", 1.0, 8.0, 4.0, "rods"}});
}

// Expects fn to throw E with a message containing `needle`.
template <typename E, typename F>
void expect_error_naming(F fn, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << "no exception; expected one naming '" << needle << "'";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ParamSpec, RejectsDuplicateNames) {
  expect_error_naming<ParamError>([] { ParamSpec({{"a", 0, 1, 0.5, ""}, {"a", 0, 2, 1, ""}}); }, "'a'");
}

TEST(ParamSpec, RejectsMinNotBelowMax) {
  expect_error_naming<ParamError>([] { ParamSpec({{"flat", 1, 1, 1, ""}}); }, "'flat'");
  expect_error_naming<ParamError>([] { ParamSpec({{"reversed", 2, 1, 1.5, ""}}); }, "'reversed'");
}

TEST(ParamSpec, RejectsDefaultOutsideRange) {
  expect_error_naming<ParamError>([] { ParamSpec({{"d", 0, 1, 1.5, ""}}); }, "'d'");
  expect_error_naming<ParamError>([] { ParamSpec({{"n", 0, 1, std::nan(""), ""}}); }, "'n'");
}

TEST(ParamSpec, RejectsEmptyName) {
  EXPECT_THROW(ParamSpec({{"", 0, 1, 0, ""}}), ParamError);
}

TEST(ParamSpec, LooksUpNames) {
  const ParamSpec spec = three_params();
  ASSERT_EQ(spec.size(), 3u);
  EXPECT_EQ(spec.index_of("rod.count"), 2u);
  EXPECT_FALSE(spec.find("rod.length").has_value());
  expect_error_naming<ParamError>([&] { spec.index_of("rod.length"); }, "'rod.length'");
  EXPECT_EQ(spec.defaults(), (Params{1.0, 0.0, 4.0}));
}

TEST(ParamSpec, NormalizationRoundTrips) {
  const ParamSpec spec = three_params();
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    Params raw(spec.size());
    for (size_t i = 0; i < spec.size(); ++i)
      raw[i] = std::uniform_real_distribution<double>(spec[i].min, spec[i].max)(rng);
    const std::vector<double> unit = spec.normalize(raw);
    for (double u : unit) {
      EXPECT_GE(u, 0.0);
      EXPECT_LE(u, 1.0);
    }
    const Params back = spec.denormalize(unit);
    for (size_t i = 0; i < spec.size(); ++i) EXPECT_NEAR(back[i], raw[i], 1e-12);
  }
  const std::vector<double> ends = spec.normalize({0.1, 1.0, 1.0});
  EXPECT_NEAR(ends[0], 0.0, 1e-12);
  EXPECT_NEAR(ends[1], 1.0, 1e-12);
}

TEST(ParamSpec, DenormalizeClampsAndChecks) {
  const ParamSpec spec = three_params();
  const Params raw = spec.denormalize({-0.5, 1.5, 0.5});
  EXPECT_NEAR(raw[0], 0.1, 1e-12);
  EXPECT_NEAR(raw[1], 1.0, 1e-12);
  EXPECT_NEAR(raw[2], 4.5, 1e-12);
  EXPECT_THROW(spec.denormalize({0.5, 0.5}), ParamError);
  expect_error_naming<ParamError>([&] { spec.denormalize({0.5, std::nan(""), 0.5}); }, "'body.width'");
}

TEST(ParamSpec, WholePartsRoundsCountsAndDropsFragments) {
  Param count{"panels.count", 0.0, 8.0, 0.0, "panels"};
  count.prior.kind = ParamPrior::Kind::kCount, count.prior.lo = 2.0, count.prior.hi = 8.0;
  count.prior.absent = 0.7;
  Param lid{"lid.size", 0.0, 1.2, 0.0, "lid"};
  lid.prior.lo = 0.9, lid.prior.hi = 1.1, lid.prior.absent = 0.8;
  Param twist{"body.twist", -1.5, 1.5, 0.0, "twist"};  // absent at 0, inside its prior's range: kept
  twist.prior.lo = -0.8, twist.prior.hi = 0.8, twist.prior.absent = 0.8;
  const ParamSpec spec({count, lid, twist, {"body.height", 0.1, 2.0, 1.0, "height"}});
  // A size nearer absent than the prior's range: absent, else kept; a count rounded, and absent where it
  // rounds to fewer elements than the range in use holds (1 panel where designs have 2 to 8).
  EXPECT_EQ(spec.whole_parts({0.58, 0.3, 0.01, 0.77}), (Params{0.0, 0.0, 0.01, 0.77}));
  EXPECT_EQ(spec.whole_parts({1.2, 0.5, -0.02, 0.77}), (Params{0.0, 0.5, -0.02, 0.77}));
  EXPECT_EQ(spec.whole_parts({1.49, 0.5, 0.0, 0.77}), (Params{0.0, 0.5, 0.0, 0.77}));
  EXPECT_EQ(spec.whole_parts({1.5, 0.5, 0.0, 0.77}), (Params{2.0, 0.5, 0.0, 0.77}));
  EXPECT_EQ(spec.whole_parts({5.5, 1.15, 1.4, 0.77}), (Params{6.0, 1.15, 1.4, 0.77}));
  // An exemplar's present value widens the range in use: with a preset's lid of 0.5, 0.3 is a lid, 0.2 not.
  EXPECT_EQ(spec.whole_parts({0.58, 0.3, 0.0, 0.77}, {{0.0, 0.5, 0.0, 1.0}}), (Params{0.0, 0.3, 0.0, 0.77}));
  EXPECT_EQ(spec.whole_parts({0.58, 0.2, 0.0, 0.77}, {{0.0, 0.5, 0.0, 1.0}}), (Params{0.0, 0.0, 0.0, 0.77}));
  expect_error_naming<ParamError>([&] { spec.whole_parts({9.0, 0.0, 0.0, 1.0}); }, "'panels.count'");
}

TEST(ParamSpec, HashIsStableAndTracksChanges) {
  const ParamSpec spec = three_params();
  EXPECT_EQ(spec.hash(), three_params().hash());
  EXPECT_EQ(spec.hash().size(), 16u);
  EXPECT_EQ(spec.hash().find_first_not_of("0123456789abcdef"), std::string::npos);
  const std::string pinned = ParamSpec({{"a", 0, 1, 0.5, ""}}).hash();
  EXPECT_EQ(pinned, ParamSpec({{"a", 0, 1, 0.5, "another description"}}).hash());

  std::vector<Param> params = three_params().params();
  params[1].max = 1.5;
  EXPECT_NE(ParamSpec(params).hash(), spec.hash());
  params = three_params().params();
  params[0].min = 0.2;
  EXPECT_NE(ParamSpec(params).hash(), spec.hash());
  params = three_params().params();
  params[2].default_value = 5.0;
  EXPECT_NE(ParamSpec(params).hash(), spec.hash());
  params = three_params().params();
  params[2].name = "rod.number";
  EXPECT_NE(ParamSpec(params).hash(), spec.hash());
}

TEST(ParamSpec, HashIsPinnedAcrossRuns) {
  // FNV-1a 64 of names and "%.9g" ranges, computed independently (Python) and pinned: saved datasets and
  // bundles carry this hash, so it must not drift between builds or runs.
  EXPECT_EQ(three_params().hash(), "1e89ff1e15b93226");
}

TEST(ParamSpec, ValidateNamesTheParameter) {
  const ParamSpec spec = three_params();
  EXPECT_NO_THROW(spec.validate({1.0, 0.0, 4.0}));
  expect_error_naming<ParamError>([&] { spec.validate({1.0, 0.0}); }, "expected 3");
  expect_error_naming<ParamError>([&] { spec.validate({2.5, 0.0, 4.0}); }, "'body.height'");
  expect_error_naming<ParamError>([&] { spec.validate({1.0, -1.01, 4.0}); }, "'body.width'");
  expect_error_naming<ParamError>([&] { spec.validate({1.0, 0.0, std::nan("")}); }, "'rod.count'");
  expect_error_naming<ParamError>([&] { spec.validate({1.0, 0.0, INFINITY}); }, "'rod.count'");
}

TEST(ParamSpec, FromMapOverridesDefaults) {
  const ParamSpec spec = three_params();
  EXPECT_EQ(spec.from_map({{"body.width", 0.25}}), (Params{1.0, 0.25, 4.0}));
  EXPECT_EQ(spec.from_map({}), spec.defaults());
  expect_error_naming<ParamError>([&] { spec.from_map({{"body.depth", 0.5}}); }, "'body.depth'");
  expect_error_naming<ParamError>([&] { spec.from_map({{"rod.count", 9.0}}); }, "'rod.count'");
  expect_error_naming<ParamError>([&] { spec.from_map({{"body.height", std::nan("")}}); }, "'body.height'");
}

}  // namespace
}  // namespace procspace
