// flatlattice-reliability: the measured figures of doc/reliability.md.
//
//   flatlattice-reliability safety [N]      N random queries (forests and slots, RandomQueries.h),
//                                           each planned in certified and in sampled mode; every
//                                           exact solution checked by the brute-force oracle
//   flatlattice-reliability flight [N]      the same queries with a real quadrotor's flight limits
//                                           (withFlightLimits), certified mode; every exact
//                                           solution's thrust, tilt and body rate recomputed every
//                                           millisecond against its limits, and its body checked
//   flatlattice-reliability yaw [N]         the same queries with those limits flown by a quadrotor
//                                           frame with the yaw planned (yawQuery); every exact
//                                           solution audited (auditYawQuery): the turned frame's
//                                           contacts, every limit, yaw rate, heading, goal yaw
//   flatlattice-reliability fly [N]         the same queries flown by the flight loop (flyScene) with
//                                           sensor ranges of 2 to 5 m; every flight audited
//                                           (FlightAudit.h): contacts with the whole scene, limits,
//                                           commitments inside known space, ending at rest
//   flatlattice-reliability fly-yaw [N]     the yaw set's scenes (yawQuery) flown and audited so,
//                                           the yaw's rate, heading and goal yaw included
//   flatlattice-reliability promptness [N]  N solves of the skir query with 125 jerk inputs, the
//                                           termination condition fired at a random instant; the
//                                           latency from firing to solve() returning
//
// Exit status: 0 done (the figures are printed as Markdown); 1 a certified trajectory was unsafe
// or broke a limit, or a flight broke a promise; 2 bad input.
#include "FlightAudit.h"
#include "RandomQueries.h"
#include "YawAudit.h"

#include <flatlattice/flight/FlightLoop.h>
#include <flatlattice/io/Scene.h>
#include <flatlattice/planner/LatticePlanner.h>
#include "MotionMetrics.h"

#include <ompl/util/Console.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace ob = ompl::base;
using Clock = std::chrono::steady_clock;

namespace
{
    struct ModeCount
    {
        unsigned int exact = 0, unsafe = 0, limits = 0;
        unsigned long long expansions = 0;
    };

    int safety(unsigned int n)
    {
        ModeCount certified, sampled;
        unsigned int forests = 0, slots = 0;
        const auto t0 = Clock::now();
        for (unsigned int i = 0; i < n; ++i)
        {
            const auto q = flatlattice::bench::reliabilityQuery(i);
            (q.kind == "forest" ? forests : slots)++;
            auto cloud = std::make_shared<flatlattice::PointCloudObstacles>(q.points);
            const flatlattice::DenseMotionOracle oracle(q.body, cloud, nullptr);
            for (auto [mode, count] : {std::pair{flatlattice::PrimitiveCheck::Certified, &certified},
                                       std::pair{flatlattice::PrimitiveCheck::Sampled, &sampled}})
            {
                const auto r = flatlattice::bench::planQuery(q, cloud, mode, 30000);
                count->expansions += r.expansions;
                if (r.status != ob::PlannerStatus::EXACT_SOLUTION || !r.trajectory)
                    continue;
                ++count->exact;
                const auto m = flatlattice::measureMotion(*r.trajectory, oracle, q.limits,
                                                          flatlattice::LimitNorm::Infinity, q.low, q.high);
                if (!m.collisionFree)
                {
                    ++count->unsafe;
                    std::fprintf(stderr, "%s query %u (%s mode): contact at %.3f s\n", q.kind.c_str(), i,
                                 mode == flatlattice::PrimitiveCheck::Certified ? "certified" : "sampled",
                                 oracle.firstContact(*r.trajectory));
                }
                if (!m.limitsRespected)
                    ++count->limits;
            }
            if ((i + 1) % 50 == 0)
                std::fprintf(stderr, "safety: %u/%u queries\n", i + 1, n);
        }
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        std::printf("%u queries (%u forests, %u slots), 30,000 expansions each at most, %.0f s\n\n", n, forests, slots,
                    seconds);
        std::printf("| mode | exact solutions | in contact under the oracle | limits broken | expansions |\n");
        std::printf("|---|---|---|---|---|\n");
        for (auto [name, c] : {std::pair{"certified", &certified}, std::pair{"sampled (the paper's)", &sampled}})
            std::printf("| %s | %u | %u (%.2f %%) | %u | %llu |\n", name, c->exact, c->unsafe,
                        c->exact ? 100.0 * c->unsafe / c->exact : 0.0, c->limits, c->expansions);
        return certified.unsafe == 0 && certified.limits == 0 ? 0 : 1;
    }

    /// Flight limits against the dense oracle: each query planned without and with withFlightLimits
    /// (certified mode); every exact solution's thrust, tilt and roll/pitch rate recomputed every
    /// millisecond (sampleFlight) and compared with its limits, its body checked with
    /// DenseMotionOracle. A plan the limits changed costs more than the one without them, or exists
    /// only without them: the limits bind there.
    int flight(unsigned int n)
    {
        struct Count
        {
            unsigned int queries = 0, free = 0, exact = 0, unsafe = 0, thrust = 0, tilt = 0, rate = 0, changed = 0;
            double tiltWith = 0.0, tiltWithout = 0.0, rateWith = 0.0, rateWithout = 0.0;
            unsigned long long expansions = 0;
        };
        Count forest, slot;
        const auto t0 = Clock::now();
        for (unsigned int i = 0; i < n; ++i)
        {
            const auto plain = flatlattice::bench::reliabilityQuery(i);
            const auto q = flatlattice::bench::withFlightLimits(plain);
            Count &c = q.kind == "forest" ? forest : slot;
            ++c.queries;
            auto cloud = std::make_shared<flatlattice::PointCloudObstacles>(q.points);
            const auto mode = flatlattice::PrimitiveCheck::Certified;
            const auto without = flatlattice::bench::planQuery(plain, cloud, mode, 30000);
            const bool freeSolved = without.status == ob::PlannerStatus::EXACT_SOLUTION && without.trajectory;
            if (freeSolved)
            {
                ++c.free;
                const flatlattice::SampledFlight f = flatlattice::sampleFlight(*without.trajectory);
                c.tiltWithout = std::max(c.tiltWithout, f.maxTiltDeg);
                c.rateWithout = std::max(c.rateWithout, f.maxBodyRate);
            }
            const auto r = flatlattice::bench::planQuery(q, cloud, mode, 30000);
            c.expansions += r.expansions;
            if (r.status != ob::PlannerStatus::EXACT_SOLUTION || !r.trajectory)
            {
                c.changed += freeSolved;
                continue;
            }
            ++c.exact;
            if (freeSolved && r.trajectory->cost(q.rho) > without.trajectory->cost(q.rho) * (1 + 1e-9))
                ++c.changed;
            const flatlattice::DenseMotionOracle oracle(q.body, cloud, nullptr);
            if (!oracle.collisionFree(*r.trajectory))
                ++c.unsafe;
            const flatlattice::SampledFlight f = flatlattice::sampleFlight(*r.trajectory);
            const double slack = 1e-9;
            const bool thrust = f.minThrust < q.thrustMin * (1 - slack) || f.maxThrust > q.thrustMax * (1 + slack);
            const bool tilt = f.maxTiltDeg > q.tiltMaxDeg * (1 + slack);
            const bool rate = f.maxBodyRate > q.bodyRateMax * (1 + slack);
            c.thrust += thrust;
            c.tilt += tilt;
            c.rate += rate;
            if (thrust || tilt || rate)
                std::fprintf(stderr, "%s query %u: thrust [%.6g, %.6g], tilt %.6g deg, rate %.6g rad/s\n",
                             q.kind.c_str(), i, f.minThrust, f.maxThrust, f.maxTiltDeg, f.maxBodyRate);
            c.tiltWith = std::max(c.tiltWith, f.maxTiltDeg);
            c.rateWith = std::max(c.rateWith, f.maxBodyRate);
            if ((i + 1) % 50 == 0)
                std::fprintf(stderr, "flight: %u/%u queries\n", i + 1, n);
        }
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        std::printf("%u queries, certified mode, 30,000 expansions each at most, %.0f s\n\n", n, seconds);
        std::printf(
            "| queries | solved without limits | with | in contact | thrust broken | tilt broken | "
            "body rate broken | plans the limits changed | largest tilt with (without) | largest roll/pitch "
            "rate with (without) | expansions with |\n");
        std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (auto [name, c] : {std::pair{"forests (thrust 0.5-1.6 g, tilt 35 deg, rate 2.5 rad/s at jerk)", &forest},
                               std::pair{"slots (thrust 0.3-2.5 g, tilt 70 deg)", &slot}})
            std::printf("| %u %s | %u | %u | %u | %u | %u | %u | %u | %.1f deg (%.1f) | %.2f rad/s (%.2f) | %llu |\n",
                        c->queries, name, c->free, c->exact, c->unsafe, c->thrust, c->tilt, c->rate, c->changed,
                        c->tiltWith, c->tiltWithout, c->rateWith, c->rateWithout, c->expansions);
        const unsigned int broken = forest.unsafe + forest.thrust + forest.tilt + forest.rate + slot.unsafe +
                                    slot.thrust + slot.tilt + slot.rate;
        return broken == 0 ? 0 : 1;
    }

    /// The reliability queries flown by the flight loop, each flight audited; with `yaw`, the yaw
    /// set's scenes (yawQuery: the quadrotor frame, the yaw planned, goal yaws, the heading
    /// constraint and the flight limits).
    int fly(unsigned int n, bool yaw)
    {
        std::map<std::string, unsigned int> statuses;
        unsigned int broken = 0, contacts = 0, forests = 0, slots = 0, commitments = 0, plans = 0, reused = 0;
        double flown = 0.0;
        const auto t0 = Clock::now();
        for (unsigned int i = 0; i < n; ++i)
        {
            const auto q = flatlattice::bench::reliabilityQuery(i);
            (q.kind == "forest" ? forests : slots)++;
            const flatlattice::Scene scene =
                yaw ? flatlattice::bench::yawQuery(i).scene
                    : flatlattice::bench::sceneOf(q, q.kind + " query " + std::to_string(i));
            const auto settings = flatlattice::bench::reliabilityFlightSettings(i);
            const flatlattice::FlightResult r = flatlattice::flyScene(scene, settings);
            ++statuses[flatlattice::toString(r.status)];
            commitments += static_cast<unsigned int>(r.commitments.size());
            plans += static_cast<unsigned int>(r.replans.size());
            for (const auto &p : r.replans)
                reused += p.reused ? 1 : 0;
            flown += r.executed.duration();
            const auto audit = flatlattice::bench::auditFlight(scene, settings, r);
            contacts += audit.contact ? 1 : 0;
            if (!audit.ok())
            {
                ++broken;
                std::fprintf(stderr, "%s: %s\n", scene.path.c_str(), audit.problem.c_str());
            }
            if ((i + 1) % 20 == 0)
                std::fprintf(stderr, "fly: %u/%u flights\n", i + 1, n);
        }
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        std::printf(
            "%u flights (%u forests, %u slots%s), sensor range 2-5 m, plans of at most 30,000 expansions, "
            "%.0f s\n\n",
            n, forests, slots, yaw ? "; the yaw set's frame, yaw and limits" : "", seconds);
        std::printf(
            "| reached | goal unreachable | stuck | time up | plans (reused) | commitments | flown (s) | "
            "in contact | promises broken |\n|---|---|---|---|---|---|---|---|---|\n");
        std::printf("| %u | %u | %u | %u | %u (%u) | %u | %.0f | %u | %u |\n", statuses["reached"],
                    statuses["goal unreachable"], statuses["stuck"], statuses["time up"], plans, reused, commitments,
                    flown, contacts, broken);
        return broken == 0 ? 0 : 1;
    }

    /// The yaw set (yawQuery): the reliability queries flown by the quadrotor frame with the yaw
    /// planned, every exact solution audited (auditYawQuery).
    int yaw(unsigned int n)
    {
        struct Count
        {
            unsigned int queries = 0, exact = 0, broken = 0, contact = 0, turned = 0, goalYaw = 0, heading = 0;
            double yawRate = 0.0, headingError = 0.0, tilt = 0.0;
            unsigned long long expansions = 0;
        };
        Count forest, slot;
        const auto t0 = Clock::now();
        for (unsigned int i = 0; i < n; ++i)
        {
            const auto y = flatlattice::bench::yawQuery(i);
            Count &c = i % 2 == 0 ? forest : slot;
            ++c.queries;
            c.goalYaw += std::isfinite(y.scene.goalYawTolerance);
            c.heading += std::isfinite(y.headingMinSpeed);
            const auto a = flatlattice::bench::auditYawQuery(y, 30000);
            c.expansions += a.expansions;
            if (!a.trajectory)
                continue;
            ++c.exact;
            c.contact += a.contact;
            c.turned += a.trajectory->maxYawRate() > 0.0;
            c.yawRate = std::max(c.yawRate, a.flight.maxYawRate);
            c.headingError = std::max(c.headingError, a.flight.maxHeadingErrorDeg);
            c.tilt = std::max(c.tilt, a.flight.maxTiltDeg);
            if (!a.ok())
            {
                ++c.broken;
                std::fprintf(stderr, "yaw query %u: %s\n", i, a.problem.c_str());
            }
            if ((i + 1) % 50 == 0)
                std::fprintf(stderr, "yaw: %u/%u queries\n", i + 1, n);
        }
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        std::printf("%u queries, certified mode, 30,000 expansions each at most, %.0f s\n\n", n, seconds);
        std::printf(
            "| queries | with a goal yaw | with the heading constraint | solved | in contact | any limit broken | "
            "plans that turn | largest yaw rate | largest heading error | largest tilt | expansions |\n");
        std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (auto [name, c] : {std::pair{"forests", &forest}, std::pair{"slots", &slot}})
            std::printf("| %u %s | %u | %u | %u | %u | **%u** | %u | %.3f rad/s | %.1f deg | %.1f deg | %llu |\n",
                        c->queries, name, c->goalYaw, c->heading, c->exact, c->contact, c->broken, c->turned,
                        c->yawRate, c->headingError, c->tilt, c->expansions);
        return forest.broken + slot.broken == 0 ? 0 : 1;
    }

    double quantile(std::vector<double> v, double q)
    {
        std::sort(v.begin(), v.end());
        const double pos = q * static_cast<double>(v.size() - 1);
        const auto lo = static_cast<std::size_t>(pos);
        const std::size_t hi = std::min(lo + 1, v.size() - 1);
        return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
    }

    int promptness(unsigned int n, const std::string &scenePath)
    {
        const flatlattice::Scene scene = flatlattice::Scene::load(scenePath);
        std::mt19937 rng(20261213);
        std::printf(
            "%s: %u solves per variant, the termination condition fired at a uniform instant in "
            "[0.02, 1.5] s\n\n",
            scenePath.c_str(), n);
        std::printf(
            "| variant | latency median | 90 %% | max | solves ended by the condition |\n|---|---|---|---|---|\n");
        for (const bool hierarchical : {false, true})
        {
            auto planning = flatlattice::makeScenePlanning(
                scene, "", {{"hierarchical", hierarchical ? "1" : "0"}, {"epsilon", "1"}, {"anytime", "0"}});
            std::vector<double> latency;
            for (unsigned int i = 0; i < n; ++i)
            {
                planning.planner->clear();
                const double fireAt = std::uniform_real_distribution<double>(0.02, 1.5)(rng);
                std::atomic<bool> fired{false};
                Clock::time_point firedAt;
                std::mutex m;
                std::condition_variable cv;
                bool done = false;
                const auto start = Clock::now();
                std::thread timer(
                    [&]
                    {
                        std::unique_lock<std::mutex> lock(m);
                        if (!cv.wait_until(lock, start + std::chrono::duration<double>(fireAt), [&] { return done; }))
                        {
                            firedAt = Clock::now();
                            fired = true;
                        }
                    });
                const ob::PlannerTerminationCondition ptc([&] { return fired.load(); });
                (void)planning.planner->solve(ptc);
                const auto returned = Clock::now();
                {
                    std::lock_guard<std::mutex> lock(m);
                    done = true;
                }
                cv.notify_all();
                timer.join();
                if (fired)
                    latency.push_back(std::chrono::duration<double>(returned - firedAt).count());
            }
            if (latency.empty())
                std::printf("| %s | - | - | - | 0/%u |\n", hierarchical ? "hierarchical" : "plain", n);
            else
                std::printf("| %s | %.3f ms | %.3f ms | %.3f ms | %zu/%u |\n", hierarchical ? "hierarchical" : "plain",
                            1e3 * quantile(latency, 0.5), 1e3 * quantile(latency, 0.9),
                            1e3 * *std::max_element(latency.begin(), latency.end()), latency.size(), n);
        }
        return 0;
    }
}  // namespace

int main(int argc, char **argv)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const std::string what = argc > 1 ? argv[1] : "";
    unsigned long n = 0;
    if (argc > 2)
    {
        try
        {
            std::size_t used = 0;
            n = std::stoul(argv[2], &used);
            if (used != std::string(argv[2]).size() || n == 0 || n > 1000000)
                throw std::invalid_argument("range");
        }
        catch (const std::exception &)
        {
            std::cerr << "flatlattice-reliability: N must be a whole number in 1..1000000 (got '" << argv[2] << "')\n";
            return 2;
        }
    }
    try
    {
        if (what == "safety" && argc <= 3)
            return safety(n ? static_cast<unsigned int>(n) : 1000u);
        if (what == "flight" && argc <= 3)
            return flight(n ? static_cast<unsigned int>(n) : 1000u);
        if (what == "yaw" && argc <= 3)
            return yaw(n ? static_cast<unsigned int>(n) : 1000u);
        if (what == "fly" && argc <= 3)
            return fly(n ? static_cast<unsigned int>(n) : 200u, false);
        if (what == "fly-yaw" && argc <= 3)
            return fly(n ? static_cast<unsigned int>(n) : 200u, true);
        if (what == "promptness" && argc <= 4)
            return promptness(n ? static_cast<unsigned int>(n) : 100u,
                              argc > 3 ? argv[3] : FLATLATTICE_SOURCE_DIR "/benchmarks/scenes/skir-jerk-125.yaml");
    }
    catch (const std::exception &e)
    {
        std::cerr << "flatlattice-reliability: " << e.what() << "\n";
        return 2;
    }
    std::cerr << "usage: flatlattice-reliability safety [N] | flight [N] | yaw [N] | fly [N] | fly-yaw [N] | "
                 "promptness [N [SCENE]]\n";
    return 2;
}
