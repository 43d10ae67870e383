// flatlattice-fly: flies a scene whose obstacles a sensor reveals as the vehicle goes, replanning
// as it flies, and writes the flown trajectory, every plan, a summary, a top view and the
// interactive 3-D page of the flight.
//
//   flatlattice-fly [SCENE] [--out DIR] [--sensor-range M] [--replan-period S] [--sensor-period S]
//                   [--plan-time-limit S] [--plan-expansions N] [--max-flight-time S]
//                   [--speed-limit V] [--no-reuse] [--compare-scratch] [--set key=value]...
//                   [--sample-dt S] [--no-plot]
//
// doc/flight.md describes the loop. Exit status: 0 the goal reached; 1 not reached (summary.json
// says why); 2 bad input (one message on stderr, nothing written).
#include "CommandSupport.h"

#include <flatlattice/core/FlightLimits.h>
#include <flatlattice/flight/FlightLoop.h>
#include <flatlattice/io/Scene.h>
#include <flatlattice/io/TrajectoryIO.h>

#include <ompl/util/Console.h>
#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace po = boost::program_options;
using namespace flatlattice::command;

namespace
{
    constexpr double kPi = 3.14159265358979323846;
    /// Bounds of --sample-dt, seconds (as flatlattice-plan's).
    constexpr double kMinSampleDt = 1e-4;
    constexpr double kMaxSampleDt = 10.0;
    /// Seconds between the samples of each plan drawn in the pictures.
    constexpr double kPlanSampleDt = 0.05;
    /// Time step of the dense collision check of the flown trajectory, seconds.
    constexpr double kDenseDt = 1e-3;

    const std::vector<std::string> kOutputs{"trajectory.csv", "trajectory.json", "replans.csv", "summary.json",
                                            "scene.json",     "flight.json",     "top.png",     "view.html"};
    const std::string kProgram = "flatlattice-fly";

    double median(std::vector<double> v)
    {
        if (v.empty())
            return 0.0;
        std::sort(v.begin(), v.end());
        const std::size_t n = v.size();
        return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    }

    nlohmann::json positions(const flatlattice::Trajectory &t, double dt, unsigned int dim)
    {
        nlohmann::json out = nlohmann::json::array();
        for (const auto &s : t.sample(dt))
            out.push_back(vec(s.state.p(), dim));
        return out;
    }

    /// The flight for the top view: scans, what was revealed, every plan and commitment.
    nlohmann::json flightForPlots(const flatlattice::Scene &scene, const flatlattice::FlightResult &r)
    {
        nlohmann::json j;
        nlohmann::json scans = nlohmann::json::array();
        for (const auto &s : r.scans)
            scans.push_back(vec(s, 3));
        j["scans"] = scans;
        j["shapes"] = shapesForPlots(scene, r.revealedShapes);
        j["points"] = pointsForPlots(r.revealedPoints, r.revealedCells);
        j["triangles"] = trianglesForPlots(r.revealedTriangles);
        nlohmann::json plans = nlohmann::json::array();
        for (const auto &[t, plan] : r.plans)
            plans.push_back({{"t", t}, {"positions", positions(plan, kPlanSampleDt, 3)}});
        j["plans"] = plans;
        nlohmann::json commitments = nlohmann::json::array();
        for (const auto &c : r.commitments)
            commitments.push_back({{"plan_start", c.planStart}, {"from", c.from}, {"to_goal", c.toGoal}});
        j["commitments"] = commitments;
        return j;
    }

    std::string replansCsv(const flatlattice::FlightResult &r)
    {
        std::ostringstream csv;
        csv.precision(17);
        csv << "t,start,planning_time_s,map_update_s,expansions,status,reused,cost,committed,to_goal,revealed,"
               "scratch_time_s,scratch_cost\n";
        // NaN (no plan, no comparison) is an empty field
        auto number = [&](double v) -> std::ostream & { return std::isnan(v) ? csv : csv << v; };
        for (const auto &p : r.replans)
        {
            std::string status = p.status;
            std::replace(status.begin(), status.end(), '"', '\'');
            csv << p.t << ',' << p.start << ',' << p.planningTime << ',' << p.mapTime << ',' << p.expansions << ",\""
                << status << "\"," << (p.reused ? 1 : 0) << ',';
            number(p.cost) << ',' << (p.committed ? 1 : 0) << ',' << (p.committedToGoal ? 1 : 0) << ',' << p.revealed
                           << ',';
            number(p.scratchTime) << ',';
            number(p.scratchCost) << '\n';
        }
        return csv.str();
    }

}  // namespace

int main(int argc, char **argv)
{
    ::signal(SIGXFSZ, SIG_IGN);  // a file-size limit is a reported write failure, not a signal
    std::string scenePath, outDir = "out";
    double sampleDt = 0.01, speedLimit = 0.0;
    std::vector<std::string> sets;
    bool noPlot = false, noReuse = false;
    flatlattice::FlightLoopSettings fs;
    try
    {
        po::options_description options("flatlattice-fly [SCENE] [options]");
        options.add_options()("help,h", "this help")("out", po::value(&outDir), "output directory (default out/)")(
            "sensor-range", po::value(&fs.sensorRange),
            "metres the sensor sees around each scan position (default 6; inf: the whole scene is known)")(
            "replan-period", po::value(&fs.replanPeriod), "seconds between plans (default 0.2)")(
            "sensor-period", po::value(&fs.sensorPeriod),
            "seconds of flight between scans, at most the replan period (default 0.05)")(
            "plan-time-limit", po::value(&fs.planTimeLimit),
            "wall-clock seconds per plan (default: the replan period; inf: none)")(
            "plan-expansions", po::value(&fs.planExpansions), "the planner's max_expansions per plan")(
            "max-flight-time", po::value(&fs.maxFlightTime), "seconds of flight before giving up (default 120)")(
            "speed-limit", po::value(&speedLimit), "m/s: the scene's velocity limit replaced")(
            "no-reuse", po::bool_switch(&noReuse), "search afresh at every plan (no plan reuse)")(
            "compare-scratch", po::bool_switch(&fs.compareWithScratch),
            "also search from scratch at every reused plan, recorded in replans.csv")(
            "set", po::value(&sets)->composing(), "planner parameter key=value, repeatable")(
            "sample-dt", po::value(&sampleDt), "seconds between trajectory.csv rows, 1e-4 to 10 (default 0.01)")(
            "no-plot", po::bool_switch(&noPlot), "do not draw top.png nor the 3-D page (view.html)")(
            "scene", po::value(&scenePath), "scene file (default: the bundled forest)");
        po::positional_options_description positional;
        positional.add("scene", 1);
        const po::variables_map vm = parseCommandLine(argc, argv, options, positional);
        if (vm.count("help"))
        {
            std::cout << options << "\n";
            return 0;
        }
        fs.reusePlans = !noReuse;
        if (noReuse && fs.compareWithScratch)
            throw UsageError("--compare-scratch compares reused plans: it needs plan reuse (drop --no-reuse)");
        // the flight settings are checked by checkFlight below; these mean something else on
        // the command line (0 is the library's "unset")
        if (vm.count("plan-time-limit") && !(fs.planTimeLimit > 0.0))
            throw UsageError("--plan-time-limit must be > 0 (or inf)");
        if (vm.count("speed-limit") && (!(speedLimit > 0.0) || !std::isfinite(speedLimit)))
            throw UsageError("--speed-limit must be a number > 0");
        if (vm.count("plan-expansions") && fs.planExpansions == 0)
            throw UsageError("--plan-expansions must be at least 1");
        if (!(sampleDt >= kMinSampleDt) || !(sampleDt <= kMaxSampleDt))
            throw UsageError("--sample-dt must be in 1e-4..10 s");
        if (scenePath.empty())
            scenePath = shipped("scenes/forest.yaml");
        const auto overrides = parseSets(sets);

        ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
        flatlattice::Scene scene;
        try
        {
            scene = flatlattice::Scene::load(scenePath);
            if (speedLimit > 0.0)
                scene.limits.velocity = speedLimit;
            // bad settings, a scene the sensor cannot reveal and planner settings the planner
            // refuses fail here, before the output folder is touched
            flatlattice::checkFlight(scene, fs, overrides);
        }
        catch (const std::exception &e)
        {
            throw UsageError(e.what());
        }
        prepareOutputFolder(outDir, scenePath, kOutputs, kProgram);
        std::fprintf(stderr, "flatlattice-fly: %s: flying with a %g m sensor, a plan every %g s\n", scenePath.c_str(),
                     fs.sensorRange, fs.replanPeriod);

        flatlattice::FlightResult result;
        const auto t0 = Clock::now();
        {
            const Ticker ticker(kProgram, [&] { return "flying for " + seconds(since(t0)); });
            result = flatlattice::flyScene(scene, fs, overrides);
        }
        const double wall = since(t0);

        const auto &t = result.executed;
        const flatlattice::DenseClearance dense = flatlattice::denseClearance(scene, t, kDenseDt);
        std::vector<double> times, mapTimes;
        unsigned long long expansions = 0;
        std::size_t reused = 0;
        for (const auto &p : result.replans)
        {
            times.push_back(p.planningTime);
            mapTimes.push_back(p.mapTime);
            expansions += p.expansions;
            reused += p.reused ? 1 : 0;
        }
        nlohmann::json summary;
        summary["scene"] = scenePath;
        summary["status"] = flatlattice::toString(result.status);
        summary["reached"] = result.status == flatlattice::FlightStatus::Reached;
        summary["reason"] = result.reason;
        summary["replans"] = result.replans.size();
        summary["commitments"] = result.commitments.size();
        summary["reused_plans"] = reused;
        summary["median_replan_s"] = median(times);
        summary["max_replan_s"] = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
        summary["expansions"] = expansions;
        summary["median_map_update_s"] = median(mapTimes);
        summary["max_map_update_s"] = mapTimes.empty() ? 0.0 : *std::max_element(mapTimes.begin(), mapTimes.end());
        summary["wall_time_s"] = wall;
        summary["duration"] = t.duration();
        summary["goal_time"] = std::isnan(result.goalTime) ? nlohmann::json() : nlohmann::json(result.goalTime);
        summary["collision_free"] = dense.collisionFree();
        summary["first_contact_s"] = dense.collisionFree() ? nlohmann::json() : nlohmann::json(dense.firstContact);
        summary["min_clearance"] =
            std::isinf(dense.minClearance) ? nlohmann::json() : nlohmann::json(dense.minClearance);
        summary["dense_check_dt"] = kDenseDt;
        summary["sensor_range"] = std::isinf(fs.sensorRange) ? nlohmann::json("inf") : nlohmann::json(fs.sensorRange);
        summary["sensor_period"] = fs.sensorPeriod;
        summary["replan_period"] = fs.replanPeriod;
        summary["scans"] = result.scans.size();
        summary["revealed"] = {{"points", result.revealedPoints.size()},
                               {"triangles", result.revealedTriangles.size() / 3},
                               {"shapes", result.revealedShapes.size()},
                               {"cells", result.revealedCells.size()}};
        summary["order"] = scene.order;
        summary["max_speed"] = t.maxMagnitude(1, flatlattice::LimitNorm::Euclidean);
        const flatlattice::FlightExtrema flight = flatlattice::flightExtrema(t);
        summary["attitude_continuous"] = flight.attitudeContinuous;
        summary["min_thrust"] = flight.minThrust;
        summary["max_thrust"] = flight.maxThrust;
        summary["max_tilt_deg"] = flight.maxTilt * 180.0 / kPi;
        summary["max_body_rate"] = flight.attitudeContinuous ? nlohmann::json(flight.maxBodyRate) : nlohmann::json();
        addYawSummary(summary, scene, t);

        std::map<std::string, std::string> files;
        std::ostringstream csv;
        flatlattice::writeTrajectoryCsv(csv, t, sampleDt);
        files["trajectory.csv"] = csv.str();
        files["trajectory.json"] = flatlattice::trajectoryToJson(t);
        files["replans.csv"] = replansCsv(result);
        files["summary.json"] = summary.dump(2) + "\n";
        files["scene.json"] = sceneForPlots(scene).dump() + "\n";
        files["flight.json"] = flightForPlots(scene, result).dump() + "\n";
        {
            const HoldSignals hold;
            OutputSet outputs(outDir, kOutputs, kProgram);
            for (const auto &[name, content] : files)
                outputs.write(name, content);
            if (!noPlot)
                drawOutputs(outputs, kProgram,
                            {{"fly_plot.py", ".png", "top.png"}, {"view.py", ".html", "the 3-D page (view.html)"}});
            outputs.commit();
        }
        std::fprintf(
            stderr,
            "flatlattice-fly: %s after %.2f s of flight, %zu plans (median %.1f ms, max %.1f ms), %s; wrote %s/\n",
            summary["status"].get<std::string>().c_str(), t.duration(), result.replans.size(), 1e3 * median(times),
            1e3 * summary["max_replan_s"].get<double>(), dense.collisionFree() ? "no contact" : "CONTACT",
            outDir.c_str());
        return result.status == flatlattice::FlightStatus::Reached ? 0 : 1;
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "flatlattice-fly: %s\n", e.what());
        return 2;
    }
}
