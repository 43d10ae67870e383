#include "flatlattice/core/Polynomial.h"

#include "TestUtil.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

using flatlattice::Polynomial;

namespace
{
    Polynomial fromRoots(const std::vector<double> &roots, double lead)
    {
        Polynomial p({lead});
        for (double r : roots)
            p = p * Polynomial({-r, 1.0});
        return p;
    }
}  // namespace

TEST(Polynomial, EvaluatesDerivesAndIntegrates)
{
    const Polynomial p({1.0, -2.0, 3.0});  // 1 - 2t + 3t^2
    EXPECT_DOUBLE_EQ(p(2.0), 9.0);
    EXPECT_EQ(p.degree(), 2);
    EXPECT_DOUBLE_EQ(p.derivative()(2.0), 10.0);
    EXPECT_DOUBLE_EQ(p.integrate(0.0, 2.0), 2.0 - 4.0 + 8.0);
    EXPECT_EQ(Polynomial({0.0, 0.0}).degree(), -1);
    EXPECT_TRUE(Polynomial({0.0}).realRoots(-1.0, 1.0).empty());
}

namespace
{
    /// Oracle: 20,000 polynomials of degree 1-8 built from random roots (drawn by `root`); every
    /// root in the interval (drawn by `interval`) must come back, each once. Clustered roots are
    /// ill-conditioned (their error grows as eps / separation^(degree-1)): only polynomials whose
    /// roots are 0.01 apart count (`tried`); touching roots have their own test.
    template <class Root, class Interval>
    void expectEveryRootFound(flatlattice::test::Random &rng, Root root, Interval interval, int &tried)
    {
        tried = 0;
        for (int trial = 0; trial < 20000; ++trial)
        {
            const int degree = rng.integer(1, 8);
            std::vector<double> roots;
            for (int i = 0; i < degree; ++i)
                roots.push_back(root(rng));
            std::sort(roots.begin(), roots.end());
            bool separated = true;
            for (std::size_t i = 1; i < roots.size(); ++i)
                separated = separated && roots[i] - roots[i - 1] > 1e-2;
            if (!separated)
                continue;
            ++tried;
            const Polynomial p = fromRoots(roots, rng.uniform(0.5, 2.0) * (rng.integer(0, 1) ? 1.0 : -1.0));
            const auto [lo, hi] = interval(rng);
            const auto found = p.realRoots(lo, hi);
            std::vector<double> expected;
            for (double r : roots)
                if (r >= lo && r <= hi)
                    expected.push_back(r);
            ASSERT_EQ(found.size(), expected.size()) << "trial " << trial << " degree " << degree;
            for (std::size_t i = 0; i < found.size(); ++i)
                EXPECT_NEAR(found[i], expected[i], 1e-8) << "trial " << trial;
        }
    }
}  // namespace

TEST(Polynomial, FindsEveryRootOfRandomPolynomials)
{
    flatlattice::test::Random rng;
    int tried = 0;
    expectEveryRootFound(
        rng, [](flatlattice::test::Random &r) { return r.uniform(-3.0, 3.0); },
        [](flatlattice::test::Random &) { return std::pair<double, double>(-2.0, 2.0); }, tried);
    EXPECT_GT(tried, 5000);
}

// The same on [lo, 2], lo >= 0 (as the LQMT minimisations and the primitives' extrema ask), with
// roots of both signs: intervals that start at or beyond 0 and exclude negative roots.
TEST(Polynomial, FindsEveryRootOnANonNegativeInterval)
{
    flatlattice::test::Random rng(31);
    int tried = 0;
    expectEveryRootFound(
        rng,
        [](flatlattice::test::Random &r)
        { return r.integer(0, 2) == 0 ? r.uniform(0.05, 3.0) : r.uniform(-3.0, -0.05); },
        [](flatlattice::test::Random &r)
        { return std::pair<double, double>(r.integer(0, 3) == 0 ? 0.0 : r.uniform(0.0, 1.0), 2.0); },
        tried);
    EXPECT_GT(tried, 5000);
}

TEST(Polynomial, ReportsTouchingDoubleRoots)
{
    // (t - 1)^2 (t + 2): the double root at 1 has no sign change
    const Polynomial p = fromRoots({1.0, 1.0, -2.0}, 1.0);
    const auto roots = p.realRoots(-3.0, 3.0);
    ASSERT_EQ(roots.size(), 2u);
    EXPECT_NEAR(roots[0], -2.0, 1e-12);
    EXPECT_NEAR(roots[1], 1.0, 1e-7);
    const auto quad = Polynomial({1.0, -2.0, 1.0}).realRoots(0.0, 2.0);
    ASSERT_EQ(quad.size(), 1u);
    EXPECT_DOUBLE_EQ(quad[0], 1.0);
}

TEST(Polynomial, RootsAtTheInterval)
{
    const Polynomial p({0.0, -1.0, 0.0, 1.0});  // t^3 - t: roots -1, 0, 1
    const auto roots = p.realRoots(0.0, 1.0);
    ASSERT_EQ(roots.size(), 2u);
    EXPECT_DOUBLE_EQ(roots[0], 0.0);
    EXPECT_NEAR(roots[1], 1.0, 1e-15);
    EXPECT_TRUE(p.realRoots(2.0, 1.0).empty());
}

// Coefficients with one sign change (one positive root; the others negative or complex) or none,
// on intervals at or beyond 0: the root comes back exactly when it lies in the interval, its ends
// included, and never a root that is not there.
TEST(Polynomial, OneSignChangeGivesTheSinglePositiveRoot)
{
    // (t - 1.5)(t + 1)(t + 2)(t^2 + t + 1): one sign change
    const Polynomial p = fromRoots({1.5, -1.0, -2.0}, 1.0) * Polynomial({1.0, 1.0, 1.0});
    for (const auto &[lo, hi] : std::vector<std::pair<double, double>>{{0.0, 3.0}, {1.0, 1.6}, {1.5, 2.0}, {1.0, 1.5}})
    {
        const auto roots = p.realRoots(lo, hi);
        ASSERT_EQ(roots.size(), 1u) << lo << " " << hi;
        EXPECT_NEAR(roots[0], 1.5, 1e-12);
    }
    EXPECT_TRUE(p.realRoots(0.0, 1.4).empty());
    EXPECT_TRUE(p.realRoots(1.6, 5.0).empty());
    // no sign change: no positive root
    const Polynomial q = fromRoots({-0.5, -1.0, -3.0}, 2.0) * Polynomial({1.0, 1.0, 1.0});
    EXPECT_TRUE(q.realRoots(0.0, 100.0).empty());
    EXPECT_EQ(q.realRoots(-4.0, 0.0).size(), 3u);  // (the negative ones, found the general way)
}

// Intervals beyond 0 (the LQMT minimisations start at T_min > 0): roots on both sides of lo, at lo
// itself and just beyond it, where the shifted coefficients' signs are uncertain.
TEST(Polynomial, RootsBeyondAPositiveLowerEnd)
{
    // (t - 0.5)(t - 1)(t + 1)(t^2 + 1) on [0.5, 2]: the roots at lo and inside
    const Polynomial p = fromRoots({0.5, 1.0, -1.0}, 1.0) * Polynomial({1.0, 0.0, 1.0});
    const auto roots = p.realRoots(0.5, 2.0);
    ASSERT_EQ(roots.size(), 2u);
    EXPECT_DOUBLE_EQ(roots[0], 0.5);
    EXPECT_NEAR(roots[1], 1.0, 1e-12);
    // one root beyond lo (three below it): found inside, absent when the interval stops short
    const Polynomial q = fromRoots({0.2, 0.3, 0.4, 1.7}, -2.0) * Polynomial({2.0, 1.0, 1.0});
    ASSERT_EQ(q.realRoots(0.45, 3.0).size(), 1u);
    EXPECT_NEAR(q.realRoots(0.45, 3.0)[0], 1.7, 1e-12);
    EXPECT_TRUE(q.realRoots(0.45, 1.6).empty());
    EXPECT_EQ(q.realRoots(0.25, 3.0).size(), 3u);
    // roots 1e-9 beyond lo and a cluster of two beyond them: none lost
    const Polynomial r = fromRoots({1.0 + 1e-9, 1.5, 1.5 + 1e-3}, 1.0);
    EXPECT_EQ(r.realRoots(1.0, 2.0).size(), 3u);
}

// A double root at the interval's lower end, where the shifted polynomial's constant and linear
// coefficients are rounding noise: the simple root beyond it is never lost (2,000 random cases).
TEST(Polynomial, ADoubleRootAtTheLowerEndHidesNoOtherRoot)
{
    flatlattice::test::Random rng(77);
    for (int trial = 0; trial < 2000; ++trial)
    {
        const double r1 = rng.uniform(0.1, 1.0), r2 = r1 + rng.uniform(0.05, 0.5);
        const Polynomial p = fromRoots({r1, r1, r2}, rng.uniform(0.5, 2.0)) * Polynomial({1.0, 0.0, 1.0});
        const auto roots = p.realRoots(r1, r2 + 0.5);
        ASSERT_FALSE(roots.empty()) << "trial " << trial;
        EXPECT_NEAR(roots.back(), r2, 1e-9) << "trial " << trial;
    }
}
