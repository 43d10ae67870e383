/// @file TestUtil.h
/// @brief Seeded random generators and the scratch folder shared by the tests.
#pragma once

#include "flatlattice/core/Primitive.h"
#include "flatlattice/core/Trajectory.h"
#include "flatlattice/core/Types.h"

#include <gtest/gtest.h>

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace flatlattice::test
{
    /// A folder of this test process's own, made fresh (mkdtemp) under the system's temporary
    /// folder on first use and removed with its contents when the process exits; ends in '/'.
    /// Two builds testing at once never share a file name.
    inline const std::string &tempDir()
    {
        struct Folder
        {
            std::string path;
            Folder()
            {
                std::string base = ::testing::TempDir();
                if (base.empty() || base.back() != '/')
                    base += '/';
                std::vector<char> name(base.begin(), base.end());
                for (const char c : std::string("flatlattice-test-XXXXXX"))
                    name.push_back(c);
                name.push_back('\0');
                if (::mkdtemp(name.data()) == nullptr)
                    throw std::runtime_error("cannot make a temporary folder under " + base);
                path = std::string(name.data()) + "/";
            }
            ~Folder()
            {
                std::error_code ec;
                std::filesystem::remove_all(path, ec);
            }
        };
        static const Folder folder;
        return folder.path;
    }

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

    /// The message of the exception of type E that f throws, or "" when it throws none.
    template <class E, class F>
    std::string messageOf(F &&f)
    {
        try
        {
            f();
        }
        catch (const E &e)
        {
            return e.what();
        }
        return "";
    }

    /// The message of the std::invalid_argument that f throws, or "no exception".
    template <typename F>
    std::string invalidArgumentOf(F &&f)
    {
        const std::string message = messageOf<std::invalid_argument>(std::forward<F>(f));
        return message.empty() ? "no exception" : message;
    }

    /// A trajectory of `pieces` random inputs (|u_i| <= 3) from a random state, each held for tau
    /// seconds (random in [0.1, 0.8] when tau <= 0).
    inline Trajectory randomTrajectory(Random &rng, unsigned int dim, unsigned int order, int pieces, double tau = -1.0)
    {
        Trajectory traj(dim, order, rng.state(order, dim, 1.0));
        for (int i = 0; i < pieces; ++i)
            traj.append(rng.vector(3.0, dim), tau > 0.0 ? tau : rng.uniform(0.1, 0.8));
        return traj;
    }

    /// A random 3-D primitive of the given order around the box [0, 4]^3 (velocity up to 3,
    /// acceleration 6, jerk 20 per axis, an input of the order's scale, 0.1-1 s): the poses of the
    /// collision-checking tests.
    inline Primitive randomPrimitive(Random &rng, unsigned int order)
    {
        FlatState s;
        s.p() = Vec3(rng.uniform(0, 4), rng.uniform(0, 4), rng.uniform(0, 4));
        if (order > 1)
            s.v() = rng.vector(3.0, 3);
        if (order > 2)
            s.a() = rng.vector(6.0, 3);
        if (order > 3)
            s.j() = rng.vector(20.0, 3);
        const double uScale = order == 1 ? 3.0 : order == 2 ? 8.0 : order == 3 ? 30.0 : 100.0;
        return Primitive(s, rng.vector(uScale, 3), rng.uniform(0.1, 1.0), order, 3);
    }

    /// Writes `text` as an occupancy map file named after `name` in the test's folder; its path.
    inline std::string writeGrid(const std::string &name, const std::string &text)
    {
        const std::string path = flatlattice::test::tempDir() + "grid_" + name + ".yaml";
        std::ofstream(path) << text;
        return path;
    }

    /// A random 3-D grid in the authors' format.
    inline std::string randomGrid3d(flatlattice::test::Random &rng, int nx, int ny, int nz, double fill)
    {
        std::ostringstream s;
        s << "- start: [0.25, 0.25, 0.25]\n- goal: [1, 1, 1]\n- origin: [-0.5, 0.25, 0]\n- dim: [" << nx << ", " << ny
          << ", " << nz << "]\n- resolution: 0.1\n- data: [";
        for (int i = 0; i < nx * ny * nz; ++i)
            s << (i ? ", " : "") << (rng.uniform(0, 1) < fill ? 100 : (rng.uniform(0, 1) < 0.5 ? 0 : -1));
        s << "]\n";
        return s.str();
    }
}  // namespace flatlattice::test
