#include "stats/sobol_indices.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

using namespace hrcsim::stats;

namespace {

// The model at every point of the design: f(A), f(B) and f(AB_i) for each input.
template <typename F>
SobolIndices indices_of(const F& f, std::size_t n, std::size_t d, std::uint64_t shift, int bootstrap = 0) {
  const SaltelliDesign design = saltelli_design(n, d, shift);
  std::vector<double> fa, fb;
  std::vector<std::vector<double>> fab(d);
  for (std::size_t j = 0; j < n; ++j) {
    fa.push_back(f(design.a[j]));
    fb.push_back(f(design.b[j]));
    for (std::size_t i = 0; i < d; ++i)
      fab[i].push_back(f(design.ab(i, j)));
  }
  return sobol_indices(fa, fb, fab, bootstrap, shift + 1);
}

const auto ishigami_model = [](const std::vector<double>& u) { return ishigami(u); };

} // namespace

TEST(IshigamiIndices, ClosedFormValues) {
  // S1 = (0.3139, 0.4424, 0), ST = (0.5576, 0.4424, 0.2437) for a = 7, b = 0.1 (Saltelli et al.
  // 2008, "Global Sensitivity Analysis: The Primer", table of the Ishigami function).
  const auto exact = ishigami_indices();
  EXPECT_NEAR(exact[0].s1, 0.3139, 1e-4);
  EXPECT_NEAR(exact[1].s1, 0.4424, 1e-4);
  EXPECT_EQ(exact[2].s1, 0.0);
  EXPECT_NEAR(exact[0].st, 0.5576, 1e-4);
  EXPECT_NEAR(exact[1].st, 0.4424, 1e-4);
  EXPECT_NEAR(exact[2].st, 0.2437, 1e-4);
}

TEST(SobolIndices, IshigamiWithinTwoHundredthsAtN8192) {
  const auto exact = ishigami_indices();
  const SobolIndices got = indices_of(ishigami_model, 8192, 3, 0);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(got.inputs[i].s1, exact[i].s1, 0.02) << "x" << i + 1;
    EXPECT_NEAR(got.inputs[i].st, exact[i].st, 0.02) << "x" << i + 1;
  }
  EXPECT_NEAR(got.variance, 13.8446, 0.2);
}

TEST(SobolIndices, IshigamiBootstrapIntervalsCoverTheTruthOverRandomisedDesigns) {
  // Twenty independent randomised designs (N = 1024, 200 resamples): the 95 % intervals of the six
  // indices must hold the exact value at least 90 % of the time.
  const auto exact = ishigami_indices();
  int covered = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const SobolIndices got = indices_of(ishigami_model, 1024, 3, seed, 200);
    for (std::size_t i = 0; i < 3; ++i) {
      covered += got.inputs[i].s1_lower <= exact[i].s1 && exact[i].s1 <= got.inputs[i].s1_upper;
      covered += got.inputs[i].st_lower <= exact[i].st && exact[i].st <= got.inputs[i].st_upper;
      total += 2;
    }
  }
  EXPECT_GE(covered, 0.9 * total) << covered << " of " << total;
  std::printf("bootstrap 95 %% intervals held the exact index %d of %d times\n", covered, total);
}

TEST(SobolIndices, SobolGFunctionAndANegligibleInput) {
  const std::vector<double> a = {0, 1, 4.5, 9, 99, 99, 99, 99};
  const auto exact = sobol_g_indices(a);
  const SobolIndices got =
      indices_of([&a](const std::vector<double>& u) { return sobol_g(u, a); }, 8192, a.size(), 0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(got.inputs[i].s1, exact[i].s1, 0.02) << "input " << i;
    EXPECT_NEAR(got.inputs[i].st, exact[i].st, 0.02) << "input " << i;
  }
  EXPECT_LT(got.inputs[7].st, 0.01) << "a = 99: negligible";
  // An input the output does not read at all gets exactly ST = 0 (f(AB_i) = f(A) row by row).
  const SobolIndices unread = indices_of(
      [](const std::vector<double>& u) { return std::sin(6 * u[0]) + u[1] * u[1]; }, 256, 3, 5);
  EXPECT_EQ(unread.inputs[2].st, 0.0);
  EXPECT_EQ(unread.inputs[2].s1, 0.0);
}

TEST(SaltelliDesign, SobolPointsInTheUnitCubeAndBadSizesRejected) {
  const SaltelliDesign d = saltelli_design(4, 2);
  EXPECT_EQ(d.a[0], (std::vector<double>{0.5, 0.5})); // Boost's sequence starts at 1/2
  EXPECT_EQ(d.a[1], (std::vector<double>{0.75, 0.25}));
  EXPECT_EQ(d.ab(1, 1), (std::vector<double>{0.75, d.b[1][1]}));
  for (const auto& row : saltelli_design(64, 5, 9).b)
    for (double x : row) {
      EXPECT_GE(x, 0.0);
      EXPECT_LT(x, 1.0);
    }
  EXPECT_THROW(saltelli_design(1000, 3), std::invalid_argument);
  EXPECT_THROW(saltelli_design(0, 3), std::invalid_argument);
  EXPECT_THROW(saltelli_design(8, 0), std::invalid_argument);
  EXPECT_THROW(sobol_indices({1, 2}, {1}, {{1, 2}}), std::invalid_argument);
}

TEST(SobolIndices, IshigamiSecondOrderIsTheX1X3InteractionAlone) {
  const std::size_t n = 8192, d = 3;
  const SaltelliDesign design = saltelli_design(n, d);
  std::vector<double> fa, fb;
  std::vector<std::vector<double>> fab(d), fba(d);
  for (std::size_t j = 0; j < n; ++j) {
    fa.push_back(ishigami(design.a[j]));
    fb.push_back(ishigami(design.b[j]));
    for (std::size_t i = 0; i < d; ++i) {
      fab[i].push_back(ishigami(design.ab(i, j)));
      fba[i].push_back(ishigami(design.ba(i, j)));
    }
  }
  const auto pairs = sobol_second_order(fa, fb, fab, fba, 50, 3);
  ASSERT_EQ(pairs.size(), 3u);
  const double s13 = ishigami_indices()[2].st; // 0.2437
  EXPECT_EQ(pairs[1].i, 0u);
  EXPECT_EQ(pairs[1].j, 2u);
  EXPECT_NEAR(pairs[0].s2, 0.0, 0.05) << "x1 x2";
  EXPECT_NEAR(pairs[1].s2, s13, 0.05) << "x1 x3";
  EXPECT_NEAR(pairs[2].s2, 0.0, 0.05) << "x2 x3";
  EXPECT_LE(pairs[1].lower, pairs[1].s2);
  EXPECT_GE(pairs[1].upper, pairs[1].s2);
}
