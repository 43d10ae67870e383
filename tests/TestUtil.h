/// @file TestUtil.h
/// @brief Seeded random generators shared by the tests.
#pragma once

#include "flatlattice/Types.h"

#include <random>

namespace flatlattice::test
{
    /// Every test draws from a fixed seed so failures reproduce.
    constexpr unsigned int kSeed = 20261213;

    class Random
    {
    public:
        explicit Random(unsigned int seed = kSeed) : gen_(seed) {}
        double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen_); }
        int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(gen_); }
        Vec3 vector(double scale, unsigned int dim)
        {
            Vec3 v(uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale));
            if (dim == 2)
                v.z() = 0.0;
            return v;
        }
        /// A state of the given order with derivative m drawn in [-scale^m... ] boxes.
        FlatState state(unsigned int order, unsigned int dim, double scale = 2.0)
        {
            FlatState s;
            for (unsigned int m = 0; m < order; ++m)
                s.d[m] = vector(scale, dim);
            return s;
        }
        std::mt19937 &engine() { return gen_; }

    private:
        std::mt19937 gen_;
    };
}  // namespace flatlattice::test
