// Google Benchmark micro-benchmarks: ellipsoid checks against clouds of 10^4 to 10^7 points,
// whole-primitive checks in both modes, primitive generation with limit checks, and the planner's
// expansions per second on the authors' corridor.
//   flatlattice-micro [--benchmark_filter=...]   (the corridor map: FLATLATTICE_CORRIDOR or examples/scenes/mpl)
#include <flatlattice/collision/EllipsoidValidityChecker.h>
#include <flatlattice/collision/GridValidityChecker.h>
#include <flatlattice/collision/OccupancyGrid.h>
#include <flatlattice/collision/PointCloudObstacles.h>
#include <flatlattice/ompl/FlatStateSpace.h>
#include <flatlattice/planner/LatticePlanner.h>

#include "Queries.h"

#include <benchmark/benchmark.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/util/Console.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <random>

namespace ob = ompl::base;
using flatlattice::Vec3;

namespace
{
    constexpr unsigned int kSeed = 20261213;
    const Vec3 kWorld(20.0, 20.0, 6.0);  // the clouds fill a room of this size

    /// A cloud like a scanned room: points on the faces of random boxes (walls, pillars, furniture).
    std::vector<Vec3> roomCloud(std::size_t n)
    {
        std::mt19937 gen(kSeed);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        struct Box
        {
            Vec3 lo, size;
        };
        std::vector<Box> boxes;
        for (int i = 0; i < 60; ++i)
        {
            const Vec3 size(0.2 + 2.0 * u(gen), 0.2 + 2.0 * u(gen), 0.5 + 5.0 * u(gen));
            boxes.push_back({Vec3(u(gen) * kWorld.x(), u(gen) * kWorld.y(), 0.0), size});
        }
        std::vector<Vec3> pts;
        pts.reserve(n);
        while (pts.size() < n)
        {
            const Box &b = boxes[pts.size() % boxes.size()];
            Vec3 p(u(gen), u(gen), u(gen));
            const int face = static_cast<int>(u(gen) * 6.0) % 6;
            p[face / 2] = face % 2;  // on one face of the unit cube
            pts.push_back(b.lo + p.cwiseProduct(b.size));
        }
        return pts;
    }

    /// One cloud per (size, structure), built once and shared by the runs.
    const flatlattice::PointCloudObstacles &cloud(std::size_t n, bool field)
    {
        static std::map<std::pair<std::size_t, bool>, std::unique_ptr<flatlattice::PointCloudObstacles>> cache;
        auto &slot = cache[{n, field}];
        if (!slot)
        {
            flatlattice::PointCloudSettings s;
            if (!field)
                s.distanceFieldResolution = 0.0;
            slot = std::make_unique<flatlattice::PointCloudObstacles>(roomCloud(n), s);
        }
        return *slot;
    }

    std::vector<flatlattice::BodyPose> randomPoses(std::size_t n)
    {
        std::mt19937 gen(kSeed + 1);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::vector<flatlattice::BodyPose> poses(n);
        for (auto &p : poses)
        {
            p.position = Vec3(u(gen) * kWorld.x(), u(gen) * kWorld.y(), u(gen) * kWorld.z());
            const Vec3 a((u(gen) - 0.5) * 16.0, (u(gen) - 0.5) * 16.0, (u(gen) - 0.5) * 8.0);
            p.zAxis = flatlattice::EllipsoidBody::pose(Vec3::Zero(), a).zAxis;
        }
        return poses;
    }

    void ellipsoidChecks(benchmark::State &state, bool field)
    {
        const auto n = static_cast<std::size_t>(state.range(0));
        const auto &obstacles = cloud(n, field);
        const auto poses = randomPoses(4096);
        const flatlattice::EllipsoidBody body(0.3, 0.1);
        std::size_t i = 0, hits = 0;
        for (auto _ : state)
        {
            hits += obstacles.collides(body, poses[i++ & 4095]);
            benchmark::DoNotOptimize(hits);
        }
        state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
        state.counters["colliding"] = static_cast<double>(hits) / static_cast<double>(state.iterations());
    }

    void BM_EllipsoidCheckKdTree(benchmark::State &state)
    {
        ellipsoidChecks(state, false);
    }
    void BM_EllipsoidCheckField(benchmark::State &state)
    {
        ellipsoidChecks(state, true);
    }

    /// The one-off cost of the obstacle structures: KD-tree, distance field and voxel buckets.
    void BM_BuildPointCloud(benchmark::State &state)
    {
        const auto pts = roomCloud(static_cast<std::size_t>(state.range(0)));
        for (auto _ : state)
        {
            flatlattice::PointCloudObstacles obstacles(pts);
            benchmark::DoNotOptimize(obstacles.distanceFieldVoxels());
        }
        state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
    }

    void primitiveChecks(benchmark::State &state, flatlattice::PrimitiveCheck mode)
    {
        const auto &obstacles = cloud(100000, true);
        std::shared_ptr<const flatlattice::Obstacles> shared(&obstacles, [](const flatlattice::Obstacles *) {});
        auto space = std::make_shared<flatlattice::FlatStateSpace>(
            3, 3, flatlattice::FlatLimits{5.0, 10.0, 60.0, flatlattice::LimitNorm::Infinity});
        space->setPositionBounds(Vec3::Zero(), kWorld);
        auto si = std::make_shared<ob::SpaceInformation>(space);
        flatlattice::EllipsoidCheckSettings settings;
        settings.mode = mode;
        const flatlattice::EllipsoidValidityChecker checker(si, flatlattice::EllipsoidBody(0.3, 0.1), shared, settings);
        std::mt19937 gen(kSeed + 2);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        std::vector<flatlattice::Primitive> prims;
        for (int i = 0; i < 1024; ++i)
        {
            flatlattice::FlatState s;
            s.p() = Vec3((u(gen) + 1) * 10.0, (u(gen) + 1) * 10.0, (u(gen) + 1) * 3.0);
            s.v() = Vec3(u(gen), u(gen), u(gen)) * 3.0;
            s.a() = Vec3(u(gen), u(gen), u(gen)) * 5.0;
            prims.emplace_back(s, Vec3(u(gen), u(gen), u(gen)) * 40.0, 0.2, 3, 3);
        }
        std::size_t i = 0, valid = 0;
        for (auto _ : state)
        {
            valid += checker.isPrimitiveValid(prims[i++ & 1023]);
            benchmark::DoNotOptimize(valid);
        }
        state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
        state.counters["valid"] = static_cast<double>(valid) / static_cast<double>(state.iterations());
    }

    void BM_PrimitiveCheckSampled(benchmark::State &state)
    {
        primitiveChecks(state, flatlattice::PrimitiveCheck::Sampled);
    }
    void BM_PrimitiveCheckCertified(benchmark::State &state)
    {
        primitiveChecks(state, flatlattice::PrimitiveCheck::Certified);
    }

    /// Primitive generation plus the exact per-axis limit checks (velocity, acceleration), jerk control.
    void BM_PrimitiveGenerationAndLimits(benchmark::State &state)
    {
        std::mt19937 gen(kSeed + 3);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        flatlattice::FlatState s;
        s.v() = Vec3(u(gen), u(gen), u(gen)) * 3.0;
        s.a() = Vec3(u(gen), u(gen), u(gen)) * 5.0;
        std::vector<Vec3> inputs;
        for (int i = 0; i < 125; ++i)
            inputs.emplace_back(Vec3(u(gen), u(gen), u(gen)) * 60.0);
        std::size_t i = 0, ok = 0;
        for (auto _ : state)
        {
            const flatlattice::Primitive p(s, inputs[i++ % 125], 0.2, 3, 3);
            ok += p.maxAbs(1).maxCoeff() <= 5.0 && p.maxAbs(2).maxCoeff() <= 10.0;
            benchmark::DoNotOptimize(ok);
        }
        state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
    }

    /// The corridor of issue 3 (authors' demo settings): reports expansions per second. The
    /// argument is the goal test's norm: 2 the Euclidean ball, 0 per axis (the authors' test).
    void BM_CorridorPlan(benchmark::State &state)
    {
        const char *env = std::getenv("FLATLATTICE_CORRIDOR");
        const std::string path =
            env != nullptr ? env : std::string(FLATLATTICE_SOURCE_DIR) + "/examples/scenes/mpl/corridor_map.yaml";
        static const auto grid = std::make_shared<flatlattice::OccupancyGrid>(flatlattice::OccupancyGrid::load(path));
        auto space = std::make_shared<flatlattice::FlatStateSpace>(
            2, 2, flatlattice::FlatLimits{1.0, 1.0, 1.0, flatlattice::LimitNorm::Infinity});
        space->setPositionBounds(grid->origin(), grid->upper());
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker(std::make_shared<flatlattice::GridValidityChecker>(si, grid));
        si->setup();
        unsigned long long expansions = 0;
        for (auto _ : state)
        {
            flatlattice::LatticePlanner planner(si);
            const auto pdef = flatlattice::bench::corridorQuery(si, *grid, planner);
            planner.setGoalPositionNorm(static_cast<int>(state.range(0)));
            planner.setup();
            if (planner.solve(ob::plannerNonTerminatingCondition()) != ob::PlannerStatus::EXACT_SOLUTION)
                state.SkipWithError("no solution");
            expansions += planner.expansions();
        }
        state.counters["expansions/s"] =
            benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kIsRate);
        state.counters["expansions"] = static_cast<double>(expansions) / static_cast<double>(state.iterations());
    }
}  // namespace

BENCHMARK(BM_EllipsoidCheckKdTree)->RangeMultiplier(10)->Range(10000, 10000000);
BENCHMARK(BM_EllipsoidCheckField)->RangeMultiplier(10)->Range(10000, 10000000);
BENCHMARK(BM_BuildPointCloud)->RangeMultiplier(10)->Range(10000, 10000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PrimitiveCheckSampled);
BENCHMARK(BM_PrimitiveCheckCertified);
BENCHMARK(BM_PrimitiveGenerationAndLimits);
BENCHMARK(BM_CorridorPlan)->Arg(2)->Arg(0)->Unit(benchmark::kMillisecond);

int main(int argc, char **argv)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 2;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
