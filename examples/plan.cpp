// flatlattice-plan: plans a scene file and writes the trajectory, a summary and pictures.
//
//   flatlattice-plan [SCENE] [--out DIR] [--planner NAME] [--time-limit S] [--set key=value]...
//                    [--sample-dt S] [--no-plot]
//
// After the data files it runs scripts/plot.py (the PNG pictures) and scripts/view.py (view.html,
// an interactive 3-D page) on them; either failing is a warning that leaves out its own files.
//
// Exit status: 0 a solution reaching the goal; 1 no solution (summary.json says why); 2 bad input
// (one message on stderr, nothing written).
#include "CommandSupport.h"
#include "ompl/OmplCompat.h"

#include <flatlattice/collision/EllipsoidValidityChecker.h>
#include <flatlattice/core/Flatness.h>
#include <flatlattice/core/FlightLimits.h>
#include <flatlattice/io/Scene.h>
#include <flatlattice/io/TrajectoryIO.h>
#include <flatlattice/planner/LatticePlanner.h>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/util/Console.h>
#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
namespace ob = ompl::base;
using namespace flatlattice::command;
namespace po = boost::program_options;

namespace
{
    constexpr double kPi = 3.14159265358979323846;
    /// Time limits above this many seconds (116 days) mean "no limit" and are clamped to it.
    constexpr double kMaxTimeLimit = 1e7;
    /// Bounds of --sample-dt, seconds, as the message states (the finest keeps a CSV of a 100-s
    /// flight at 10^6 rows).
    constexpr double kMinSampleDt = 1e-4;
    constexpr double kMaxSampleDt = 10.0;

    /// Every file a run may leave in the output folder. A run replaces the whole set: the files
    /// of an earlier run that this one does not write are removed, so the folder never mixes runs.
    const std::vector<std::string> kOutputs{"trajectory.csv", "trajectory.json", "summary.json",
                                            "scene.json",     "view3d.png",      "top.png",
                                            "side.png",       "profiles.png",    "view.html"};
    const std::string kProgram = "flatlattice-plan";
}  // namespace

int main(int argc, char **argv)
{
    // a file-size limit (ulimit -f) makes a write fail with EFBIG, reported, instead of a signal
    ::signal(SIGXFSZ, SIG_IGN);
    std::string scenePath, outDir = "out", plannerName;
    double timeLimit = 0.0, sampleDt = 0.01;
    std::vector<std::string> sets;
    bool noPlot = false;
    try
    {
        po::options_description options("flatlattice-plan [SCENE] [options]");
        options.add_options()("help,h", "this help")("out", po::value(&outDir), "output directory (default out/)")(
            "planner", po::value(&plannerName), "planner name (default: the scene's)")(
            "time-limit", po::value(&timeLimit),
            "seconds (default: the scene's planner.time_limit, or 10; above 1e7, no limit)")(
            "set", po::value(&sets)->composing(), "planner parameter key=value, repeatable")(
            "sample-dt", po::value(&sampleDt), "seconds between trajectory.csv rows, 1e-4 to 10 (default 0.01)")(
            "no-plot", po::bool_switch(&noPlot), "do not draw the pictures nor the 3-D page (view.html)")(
            "scene", po::value(&scenePath),
            "scene file (default: the bundled window at jerk control with flight limits)");
        po::positional_options_description positional;
        positional.add("scene", 1);
        const po::variables_map vm = parseCommandLine(argc, argv, options, positional);
        if (vm.count("help"))
        {
            std::cout << options << "\n";
            return 0;
        }
        if (!(sampleDt >= kMinSampleDt) || !(sampleDt <= kMaxSampleDt))
            throw UsageError("--sample-dt must be in 1e-4..10 s");
        if (vm.count("time-limit") && (!(timeLimit > 0.0) || !std::isfinite(timeLimit)))
            throw UsageError("--time-limit must be > 0");
        if (scenePath.empty())
            scenePath = shipped("scenes/window-flight.yaml");
        const auto overrides = parseSets(sets);

        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        const auto t0 = Clock::now();
        flatlattice::Scene scene;
        flatlattice::ScenePlanning planning;
        try
        {
            const Ticker loading(kProgram, [&] { return "loading " + scenePath + " for " + seconds(since(t0)); });
            scene = flatlattice::Scene::load(scenePath);
            planning = flatlattice::makeScenePlanning(scene, plannerName, overrides);
            planning.planner->setup();
        }
        catch (const std::exception &e)
        {
            throw UsageError(e.what());
        }
        const double setupTime = since(t0);
        if (!vm.count("time-limit"))
            timeLimit = scene.timeLimit;
        // OMPL's deadline is a clock time point in nanoseconds: beyond about 292 years it wraps
        timeLimit = std::min(timeLimit, kMaxTimeLimit);
        prepareOutputFolder(outDir, scenePath, kOutputs, kProgram);
        std::fprintf(stderr, "flatlattice-plan: %s ready in %.2f s (%zu obstacle entries); planning for at most %g s\n",
                     scenePath.c_str(), setupTime, scene.obstacleEntries.size(), timeLimit);

        const auto t1 = Clock::now();
        // each solution of an anytime search as it is found: seconds, expansions, cost
        nlohmann::json solutions = nlohmann::json::array();
        planning.planner->getProblemDefinition()->setIntermediateSolutionCallback(
            [&](const ob::Planner *planner, const std::vector<const ob::State *> &, const ob::Cost cost)
            {
                const auto *searching = dynamic_cast<const flatlattice::LatticePlanner *>(planner);
                solutions.push_back({{"time_s", since(t1)},
                                     {"expansions", searching != nullptr ? searching->expansions() : 0},
                                     {"cost", cost.value()}});
            });
        ob::PlannerStatus status;
        {
            // the progress properties are thread-safe to read while the planner runs
            const auto &props = planning.planner->getPlannerProgressProperties();
            const Ticker planningTicker(kProgram,
                                        [&]
                                        {
                                            std::string line = "planning for " + seconds(since(t1));
                                            for (const std::string key : {"expansions INTEGER", "open states INTEGER"})
                                                if (props.count(key))
                                                    line +=
                                                        ", " + key.substr(0, key.rfind(' ')) + " " + props.at(key)();
                                            return line;
                                        });
            status = planning.planner->solve(ob::timedPlannerTerminationCondition(timeLimit));
        }
        const double solveTime = since(t1);
        auto *lattice = dynamic_cast<flatlattice::LatticePlanner *>(planning.planner.get());

        nlohmann::json summary;
        summary["scene"] = scenePath;
        summary["planner"] = planning.planner->getName();
        // OMPL 1.5.2's asString() has no text for ABORT, the planner's "lattice exhausted"
        summary["status"] = flatlattice::detail::isExhausted(status) ? "Search exhausted" : status.asString();
        summary["solve_time_s"] = solveTime;
        summary["setup_time_s"] = setupTime;
        summary["order"] = scene.order;
        summary["expansions"] = lattice != nullptr ? lattice->expansions() : 0;
        summary["prior_expansions"] = lattice != nullptr ? lattice->priorExpansions() : 0;
        summary["analytic_pieces"] = lattice != nullptr ? lattice->analyticPieces() : 0;
        summary["limit_norm"] = scene.limitNorm == flatlattice::LimitNorm::Infinity ? "inf" : "2";
        if (lattice != nullptr)
            summary["rho"] = lattice->getRho();
        if (lattice != nullptr)
            summary["pruned"] = {{"beyond_limits", lattice->prunedBeyondLimits()},
                                 {"out_of_bounds", lattice->prunedOutOfBounds()},
                                 {"in_collision", lattice->prunedInCollision()}};
        std::map<std::string, std::string> files;
        int exitCode = 0;
        const auto &trajectory =
            lattice != nullptr ? lattice->getTrajectory() : std::optional<flatlattice::Trajectory>{};
        if (trajectory)
        {
            const auto &t = *trajectory;
            summary["cost"] = t.cost(lattice->getRho());
            summary["control_effort"] = t.controlEffort();
            summary["duration"] = t.duration();
            summary["max_speed"] = t.maxMagnitude(1, flatlattice::LimitNorm::Euclidean);
            summary["max_acceleration"] = t.maxMagnitude(2, flatlattice::LimitNorm::Euclidean);
            const flatlattice::FlightExtrema flight = flatlattice::flightExtrema(t);
            summary["attitude_continuous"] = flight.attitudeContinuous;
            summary["min_thrust"] = flight.minThrust;
            summary["max_thrust"] = flight.maxThrust;
            summary["max_tilt_deg"] = flight.maxTilt * 180.0 / kPi;
            // below jerk control the attitude jumps at the junctions: no body rate exists
            summary["max_body_rate"] =
                flight.attitudeContinuous ? nlohmann::json(flight.maxBodyRate) : nlohmann::json();
            addYawSummary(summary, scene, t);
            summary["goal_distance"] = (t.end().p() - scene.goal).norm();
            if (solutions.empty() && status == ob::PlannerStatus::EXACT_SOLUTION)
                solutions.push_back({{"time_s", solveTime},
                                     {"expansions", lattice->expansions()},
                                     {"cost", t.cost(lattice->getRho())}});
            std::ostringstream csv;
            flatlattice::writeTrajectoryCsv(csv, t, sampleDt);
            files["trajectory.csv"] = csv.str();
            files["trajectory.json"] = flatlattice::trajectoryToJson(t);
        }
        if (status != ob::PlannerStatus::EXACT_SOLUTION)
        {
            exitCode = 1;
            std::string why;
            const auto *ellipsoid = dynamic_cast<const flatlattice::EllipsoidValidityChecker *>(
                planning.si->getStateValidityChecker().get());
            const std::uint64_t unchecked = ellipsoid != nullptr ? ellipsoid->uncheckedPrimitives() : 0;
            if (flatlattice::detail::isExhausted(status) && unchecked > 0)
                why = "the search ran out of states, but " + std::to_string(unchecked) +
                      " primitives were refused unchecked: certifying them needs more than " +
                      std::to_string(ellipsoid->settings().maxSamples) +
                      " instants (a body this small against the speed: radius " +
                      shortNumber(ellipsoid->body().radius()) + " m, half_height " +
                      shortNumber(ellipsoid->body().halfHeight()) + " m" +
                      (ellipsoid->shape().isSingleEllipsoid() ? "" : " in its first part") +
                      ") or they pass through free fall" +
                      (ellipsoid->shape().hasOffAxisParts() ? " or tilt 90 degrees with parts off the body axis" : "");
            else if (flatlattice::detail::isExhausted(status))
            {
                why = "no solution exists on this lattice: the search ran out of states";
                if (lattice != nullptr)
                    why += " (successors pruned: " + std::to_string(lattice->prunedBeyondLimits()) +
                           " beyond the limits, " + std::to_string(lattice->prunedOutOfBounds()) +
                           " outside the bounds, " + std::to_string(lattice->prunedInCollision()) + " in collision)";
            }
            else if (status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
                why = "the time limit or max_expansions ended the search; the trajectory ends nearest the goal";
            else if (status == ob::PlannerStatus::TIMEOUT)
                why = "the time limit ended the search before any expansion";
            else
                why = "the planner reported " + status.asString();
            summary["reason"] = why;
            std::fprintf(stderr, "flatlattice-plan: no solution: %s\n", why.c_str());
        }
        summary["solutions"] = solutions;
        files["summary.json"] = summary.dump(2) + "\n";
        files["scene.json"] = sceneForPlots(scene).dump() + "\n";
        {
            const HoldSignals hold;
            OutputSet outputs(outDir, kOutputs, kProgram);
            for (const auto &[name, content] : files)
                outputs.write(name, content);
            if (trajectory && !noPlot)
                drawOutputs(outputs, kProgram,
                            {{"plot.py", ".png", "the pictures"}, {"view.py", ".html", "the 3-D page (view.html)"}});
            outputs.commit();
        }
        std::fprintf(stderr, "flatlattice-plan: %s in %.3f s, %llu expansions; wrote %s/\n",
                     summary["status"].get<std::string>().c_str(), solveTime,
                     static_cast<unsigned long long>(summary["expansions"].get<unsigned long long>()), outDir.c_str());

        return exitCode;
    }
    catch (const UsageError &e)
    {
        std::fprintf(stderr, "flatlattice-plan: %s\n", e.what());
        return 2;
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "flatlattice-plan: %s\n", e.what());
        return 2;
    }
}
