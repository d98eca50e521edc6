#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "trail/common/files.hpp"
#include "trail/common/random.hpp"
#include "trail/common/statistics.hpp"
#include "trail/common/text.hpp"
#include "trail/common/validation.hpp"

namespace trail::common {
namespace {
namespace fs = std::filesystem;

TEST(Statistics, TheMedianIsTheMiddleOrTheMeanOfTheTwoMiddles) {
  EXPECT_EQ(Median({3, 1, 2}), 2);
  EXPECT_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(Median({}, -1), -1);
  EXPECT_EQ(Median({7}), 7);
  // The order of the samples does not matter.
  EXPECT_EQ(Median({0.3, 0.1, 0.4, 0.2, 0.9, 0.6}), Median({0.9, 0.6, 0.4, 0.3, 0.2, 0.1}));
}

TEST(Statistics, QuantilesInterpolateBetweenOrderStatistics) {
  const std::vector<double> v{10, 0, 30, 20};  // sorted: 0 10 20 30
  EXPECT_EQ(Quantile(v, 0), 0);
  EXPECT_EQ(Quantile(v, 1), 30);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), Median(v));
  EXPECT_DOUBLE_EQ(Quantile(v, 0.25), 7.5);  // h = 0.75 between 0 and 10
  EXPECT_EQ(Mean(v), 15);
  EXPECT_EQ(Mean({}, -2), -2);
}

TEST(Validation, TheErrorCarriesItsKeyValueAndRuleAndTakesItsParentsKey) {
  try {
    Within("camera", [] { Require(false, "width", 7, "must be in [16, 4096]"); });
    FAIL() << "no error";
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.key(), "camera.width");
    EXPECT_EQ(e.value(), "7");
    EXPECT_EQ(e.rule(), "must be in [16, 4096]");
    EXPECT_STREQ(e.what(), "camera.width = 7 is invalid: must be in [16, 4096]");
  }
  // A list's item takes no dot.
  EXPECT_EQ(ValidationError("[2].rate_hz", "0", "must be > 0").Under("lidars").key(), "lidars[2].rate_hz");
  EXPECT_EQ(ValueText(0.25), "0.25");
  EXPECT_EQ(ValueText(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_NO_THROW(Require(true, "x", 1.0, "anything"));
}

TEST(Random, NamedStreamsDifferAndRepeat) {
  EXPECT_NE(StreamSeed(1, "world"), StreamSeed(1, "camera"));
  EXPECT_NE(StreamSeed(1, "world"), StreamSeed(2, "world"));
  Rng a(StreamSeed(5, "x")), b(StreamSeed(5, "x"));
  for (int i = 0; i < 100; ++i) {
    const double u = a.Uniform();
    EXPECT_EQ(u, b.Uniform());
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
  // Both normal transforms give standard normal deviates.
  Rng c(3);
  double sum = 0, sum2 = 0, polar = 0, polar2 = 0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    const double x = c.Normal(), y = c.NormalPolar();
    sum += x;
    sum2 += x * x;
    polar += y;
    polar2 += y * y;
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.03);
  EXPECT_NEAR(sum2 / kN, 1.0, 0.05);
  EXPECT_NEAR(polar / kN, 0.0, 0.03);
  EXPECT_NEAR(polar2 / kN, 1.0, 0.05);
}

TEST(Files, AFileIsWrittenWholeAndReadBack) {
  const fs::path dir = fs::path(TRAIL_BINARY_DIR) / "test_out" / "common_files";
  fs::remove_all(dir);
  const fs::path file = dir / "sub" / "a.txt";
  WriteFileAtomically(file, "one\ntwo\n");
  EXPECT_EQ(ReadFile(file), "one\ntwo\n");
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "sub")) ++files;
  EXPECT_EQ(files, 1u);  // no temporary file beside it
  EXPECT_THROW(ReadFile(dir / "missing.txt"), std::runtime_error);
  // A folder cannot be written as a file; nothing is left behind.
  EXPECT_THROW(WriteFileAtomically(dir / "sub", "x"), std::exception);
  EXPECT_FALSE(fs::exists((dir / "sub").string() + ".tmp"));
  fs::remove_all(dir);
}

TEST(Text, ExactNumbersReadBackAndListsJoin) {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-7, 123456789.123456789})
    EXPECT_EQ(std::strtod(Exact(v).c_str(), nullptr), v) << Exact(v);
  EXPECT_EQ(Short(212.4567), "212.5");
  EXPECT_EQ(Join({"a", "", "c"}), "a, , c");
  EXPECT_EQ(Join({}), "");
}

}  // namespace
}  // namespace trail::common
