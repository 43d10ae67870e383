// flatlattice-benchmark: LatticePlanner against OMPL's planners on one scene, with
// ompl::tools::Benchmark, writing OMPL benchmark logs (doc/benchmarks.md).
//
//   flatlattice-benchmark SCENE [--runs N] [--time-limit S] [--planners a,b,...] [--seed K]
//                         [--log FILE] [--experiment kinodynamic|geometric|both] [--memory MB]
//                         [--optimize] [--set key=value]... [--quiet]
//
// Two experiments:
//   kinodynamic  ompl::control::SimpleSetup on the scene's FlatStateSpace (the scene's order, its
//                p, v, a...) with the lattice's input bounds as a RealVectorControlSpace, the exact
//                FlatStatePropagator, the scene's validity checker, the same FlatGoalRegion.
//                Planners: lattice, lattice-hierarchical, sst, kpiece, rrt, est, pdst.
//   geometric    ompl::geometric::SimpleSetup on position (the body at hover attitude), same bounds,
//                checker and goal. Planners: lattice (velocity order), rrtstar, rrtconnect, kpiece,
//                bitstar, prmstar, fmt. No path simplification.
// Every run gets the columns of flatlattice::measureMotion (control effort, trajectory duration,
// max tilt, max speed, dense collision free, limits respected); LatticePlanner also logs its
// expansions. Exit status: 0 logs written; 2 bad input (one message on stderr, nothing written).
#include <flatlattice/FlatGoal.h>
#include <flatlattice/FlatStatePropagator.h>
#include <flatlattice/LatticePlanner.h>
#include <flatlattice/MotionMetrics.h>
#include <flatlattice/Scene.h>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/control/planners/est/EST.h>
#include <ompl/control/planners/kpiece/KPIECE1.h>
#include <ompl/control/planners/pdst/PDST.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <boost/program_options.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
namespace ob = ompl::base;
namespace oc = ompl::control;
namespace og = ompl::geometric;
namespace ot = ompl::tools;
namespace po = boost::program_options;

namespace
{
    /// Bad input: exit code 2, one message.
    struct UsageError : std::runtime_error
    {
        using std::runtime_error::runtime_error;
    };

    const std::vector<std::string> kKinodynamicPlanners = {
        "lattice", "lattice-hierarchical", "sst", "kpiece", "rrt", "est", "pdst"};
    const std::vector<std::string> kGeometricPlanners = {"lattice", "rrtstar", "rrtconnect", "kpiece",
                                                         "bitstar", "prmstar", "fmt"};

    /// BIT* without its progress properties: in OMPL 1.5.2 Benchmark's progress thread reads
    /// BIT*'s graph (ImplicitGraph::numSamples) while the planner resets it, and crashes
    /// (segmentation fault, seen here when BIT* follows another planner in one Benchmark).
    class BITstarWithoutProgress : public og::BITstar
    {
    public:
        explicit BITstarWithoutProgress(const ob::SpaceInformationPtr &si) : og::BITstar(si, "kBITstar")
        {
            plannerProgressProperties_.clear();
        }
    };

    struct Options
    {
        std::string scene;
        unsigned int runs = 10;
        double timeLimit = 10.0;
        std::vector<std::string> planners;  // empty: all
        unsigned int seed = 1;
        std::string log;
        bool kinodynamic = true, geometric = true;
        double memory = 4096.0;
        bool optimize = false;
        bool quiet = false;
        /// --set key=value: LatticePlanner parameters over the scene's (kinodynamic experiment)
        std::vector<std::pair<std::string, std::string>> overrides;
    };

    /// The kinodynamic lattice's settings: the scene's, with the goal tested as the shared
    /// FlatGoalRegion's ball (a per-axis goal_position_norm would only loosen its heuristic), then
    /// --set.
    std::vector<std::pair<std::string, std::string>> latticeOverrides(const Options &o)
    {
        std::vector<std::pair<std::string, std::string>> out{{"goal_position_norm", "2"}};
        out.insert(out.end(), o.overrides.begin(), o.overrides.end());
        return out;
    }

    std::string text(double x)
    {
        std::ostringstream out;
        out.precision(17);
        out << x;
        return out.str();
    }

    /// The body's smallest semi-axis, or half a grid cell for a point robot: the spacing at which
    /// every planner's states are checked (as EllipsoidValidityChecker's sampled mode derives it).
    double checkSpacing(const flatlattice::Scene &scene)
    {
        if (scene.grid)
            return scene.grid->resolution() / 2.0;
        return scene.body().minSemiAxis();
    }

    std::optional<flatlattice::EllipsoidBody> bodyOf(const flatlattice::Scene &scene)
    {
        if (!scene.hasBody)
            return std::nullopt;
        return scene.body();
    }

    /// What the post-run event needs to measure a run.
    struct Measure
    {
        const flatlattice::Scene *scene;
        const flatlattice::DenseMotionOracle *oracle;
        flatlattice::FlatLimits limits;
        bool geometric;
        double speed;  // geometric paths are timed at this speed (v_max)
    };

    void addMetrics(const Measure &m, const ob::PlannerPtr &planner, ot::Benchmark::RunProperties &run)
    {
        std::optional<flatlattice::Trajectory> trajectory;
        if (const auto *lattice = dynamic_cast<const flatlattice::LatticePlanner *>(planner.get()))
        {
            run["expansions INTEGER"] = std::to_string(lattice->expansions());
            run["prior expansions INTEGER"] = std::to_string(lattice->priorExpansions());
            trajectory = lattice->getTrajectory();
        }
        const ob::PathPtr path = planner->getProblemDefinition()->getSolutionPath();
        if (!trajectory && path)
        {
            try
            {
                if (m.geometric)
                    trajectory = flatlattice::trajectoryOfGeometricPath(*path->as<og::PathGeometric>(), m.speed);
                else
                    trajectory = flatlattice::trajectoryOfControlPath(*path->as<oc::PathControl>());
            }
            catch (const std::invalid_argument &e)
            {
                std::cerr << "flatlattice-benchmark: " << planner->getName()
                          << ": cannot measure the path: " << e.what() << "\n";
            }
        }
        if (!trajectory || !path)
            return;
        const flatlattice::MotionMetrics metrics = flatlattice::measureMotion(
            *trajectory, *m.oracle, m.limits, m.scene->limitNorm, m.scene->boundsLow, m.scene->boundsHigh);
        run["control effort REAL"] = text(metrics.controlEffort);
        run["trajectory duration REAL"] = text(metrics.duration);
        run["max tilt REAL"] = text(metrics.maxTilt * 180.0 / 3.14159265358979323846);
        run["max speed REAL"] = text(metrics.maxSpeed);
        run["dense collision free BOOLEAN"] = metrics.collisionFree ? "1" : "0";
        run["limits respected BOOLEAN"] = metrics.limitsRespected ? "1" : "0";
    }

    bool wanted(const Options &o, const std::string &name)
    {
        return o.planners.empty() || std::find(o.planners.begin(), o.planners.end(), name) != o.planners.end();
    }

    /// The log file of one experiment: --log as given for a single experiment, with "-kinodynamic" or
    /// "-geometric" before its extension when both run.
    std::string logName(const Options &o, const std::string &experiment)
    {
        fs::path base = o.log.empty()
                            ? fs::path(fs::path(o.scene).stem().string() + "-seed" + std::to_string(o.seed) + ".log")
                            : fs::path(o.log);
        if (o.kinodynamic && o.geometric)
            base.replace_filename(base.stem().string() + "-" + experiment + base.extension().string());
        return base.string();
    }

    /// Benchmark writes the log in one go; write it under a temporary name and rename it, so a
    /// failed or interrupted run never leaves a partial log.
    void saveLog(const ot::Benchmark &bench, const std::string &file)
    {
        const fs::path target(file);
        const fs::path tmp =
            target.parent_path() / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()));
        if (!bench.saveResultsToFile(tmp.string().c_str()))
        {
            std::error_code ec;
            fs::remove(tmp, ec);
            throw std::runtime_error("cannot write " + file);
        }
        fs::rename(tmp, target);
        std::cout << "flatlattice-benchmark: wrote " << file << "\n";
    }

    ot::Benchmark::Request request(const Options &o)
    {
        ot::Benchmark::Request r(o.timeLimit, o.memory, o.runs, 0.05, !o.quiet, false, false);
        return r;
    }

    /// Planners that should stop at their first exact solution get an objective that any solution
    /// satisfies (OMPL's asymptotically optimal planners run to the time limit otherwise).
    void setObjective(const ob::SpaceInformationPtr &si, const ob::ProblemDefinitionPtr &pdef, bool optimize)
    {
        auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
        objective->setCostThreshold(ob::Cost(optimize ? 0.0 : std::numeric_limits<double>::infinity()));
        pdef->setOptimizationObjective(objective);
    }

    void describe(ot::Benchmark &bench, const Options &o, const flatlattice::Scene &scene,
                  const std::string &experiment, unsigned int order)
    {
        bench.addExperimentParameter("scene", "VARCHAR(256)", fs::path(scene.path).filename().string());
        bench.addExperimentParameter("experiment", "VARCHAR(32)", experiment);
        bench.addExperimentParameter("control order", "INTEGER", std::to_string(order));
        bench.addExperimentParameter("first solution", "BOOLEAN", o.optimize ? "0" : "1");
        std::string settings;
        for (const auto &[key, value] : o.overrides)
            settings += (settings.empty() ? "" : " ") + key + "=" + value;
        bench.addExperimentParameter("lattice settings", "VARCHAR(256)", settings.empty() ? "scene" : settings);
    }

    void runKinodynamic(const Options &o, const flatlattice::Scene &scene, const flatlattice::DenseMotionOracle &oracle)
    {
        // the lattice first: its settings (tau, input bounds) define the control space
        auto space = std::make_shared<flatlattice::FlatStateSpace>(scene.dim, scene.order, scene.limits);
        space->setPositionBounds(scene.boundsLow, scene.boundsHigh);
        auto probe = std::make_shared<flatlattice::LatticePlanner>(std::make_shared<ob::SpaceInformation>(space));
        flatlattice::configureLatticePlanner(scene, *probe, latticeOverrides(o));
        const double tau = probe->getTau();
        const double vmax = scene.limits.velocity;
        const auto steps = static_cast<unsigned int>(std::ceil(tau * vmax / checkSpacing(scene) - 1e-9));
        const double step = tau / std::max(1u, steps);
        auto csi = flatlattice::makeFlatControlSpaceInformation(space, probe->getUMax(), probe->getUMaxZ(), step);
        // OMPL's planners hold each control for 1 to 2 tau worth of steps
        csi->setMinMaxControlDuration(1, 2 * std::max(1u, steps));
        oc::SimpleSetup ss(csi);
        ss.setStateValidityChecker(flatlattice::makeSceneValidityChecker(scene, csi));
        ob::ScopedState<> start(space);
        space->setFlatState(start.get(), scene.start);
        ss.setStartState(start);
        ss.setGoal(std::make_shared<flatlattice::FlatGoalRegion>(
            csi, scene.goalState, scene.goalTolerance, scene.goalVelocityTolerance, scene.goalAccelerationTolerance));
        setObjective(csi, ss.getProblemDefinition(), o.optimize);
        ss.setup();

        const std::string name = fs::path(scene.path).stem().string() +
                                 "-kinodynamic";  // no spaces: ompl_benchmark_statistics keeps the last word
        ot::Benchmark bench(ss, name);
        describe(bench, o, scene, "kinodynamic", scene.order);
        bench.addExperimentParameter("propagation step", "REAL", text(step));
        for (const std::string &p : kKinodynamicPlanners)
        {
            if (!wanted(o, p))
                continue;
            if (p == "lattice" || p == "lattice-hierarchical")
            {
                auto lattice = std::make_shared<flatlattice::LatticePlanner>(csi);
                flatlattice::configureLatticePlanner(scene, *lattice, latticeOverrides(o));
                lattice->setHierarchical(p == "lattice-hierarchical");
                if (p == "lattice-hierarchical")
                    lattice->setName("LatticePlannerHierarchical");
                bench.addPlanner(lattice);
            }
            else if (p == "sst")
                bench.addPlanner(std::make_shared<oc::SST>(csi));
            else if (p == "kpiece")
                bench.addPlanner(std::make_shared<oc::KPIECE1>(csi));
            else if (p == "rrt")
                bench.addPlanner(std::make_shared<oc::RRT>(csi));
            else if (p == "est")
                bench.addPlanner(std::make_shared<oc::EST>(csi));
            else if (p == "pdst")
                bench.addPlanner(std::make_shared<oc::PDST>(csi));
        }
        const Measure measure{&scene, &oracle, scene.limits, false, vmax};
        bench.setPostRunEvent([&measure](const ob::PlannerPtr &planner, ot::Benchmark::RunProperties &run)
                              { addMetrics(measure, planner, run); });
        bench.benchmark(request(o));
        saveLog(bench, logName(o, "kinodynamic"));
    }

    void runGeometric(const Options &o, const flatlattice::Scene &scene, const flatlattice::DenseMotionOracle &oracle)
    {
        // position only: a FlatStateSpace of order 1 is a RealVectorStateSpace of the positions that
        // registers a projection of its own (KPIECE1's identity projection aborts on a 2-D
        // RealVectorStateSpace in OMPL 1.5.2, and StateSpace::setup() would replace one registered
        // from outside)
        auto space = std::make_shared<flatlattice::FlatStateSpace>(scene.dim, 1, scene.limits);
        space->setPositionBounds(scene.boundsLow, scene.boundsHigh);
        og::SimpleSetup ss(space);
        const ob::SpaceInformationPtr &si = ss.getSpaceInformation();
        ss.setStateValidityChecker(flatlattice::makeSceneValidityChecker(scene, si));
        si->setStateValidityCheckingResolution(checkSpacing(scene) / space->getMaximumExtent());
        ob::ScopedState<> start(space);
        flatlattice::FlatState position;
        position.p() = scene.start.p();
        space->setFlatState(start.get(), position);
        ss.setStartState(start);
        flatlattice::FlatState goal;
        goal.p() = scene.goalState.p();
        ss.setGoal(std::make_shared<flatlattice::FlatGoalRegion>(si, goal, scene.goalTolerance));
        setObjective(si, ss.getProblemDefinition(), o.optimize);
        ss.setup();

        const std::string name = fs::path(scene.path).stem().string() + "-geometric";
        ot::Benchmark bench(ss, name);
        describe(bench, o, scene, "geometric", 1);
        const double vmax = scene.limits.velocity;
        for (const std::string &p : kGeometricPlanners)
        {
            if (!wanted(o, p))
                continue;
            if (p == "lattice")
            {
                // velocity control on position: the scene's settings, with speeds in place of the
                // scene's inputs (its order's inputs are accelerations or jerks): 5 speeds per axis
                // up to v_max, and tau = 2 tolerance / v_max, so that the lattice's positions are at
                // most the goal tolerance apart per axis and one lies in the goal ball
                auto lattice = std::make_shared<flatlattice::LatticePlanner>(si);
                flatlattice::Scene velocity = scene;
                velocity.order = 1;
                velocity.plannerParams.erase(
                    std::remove_if(velocity.plannerParams.begin(), velocity.plannerParams.end(),
                                   [](const auto &kv) { return kv.first == "order" || kv.first == "hierarchical"; }),
                    velocity.plannerParams.end());
                flatlattice::configureLatticePlanner(velocity, *lattice,
                                                     {{"u_max", text(vmax)},
                                                      {"u_max_z", text(vmax)},
                                                      {"u_samples", "2"},
                                                      {"v_max", text(vmax)},
                                                      {"tau", text(2.0 * scene.goalTolerance / vmax)},
                                                      {"goal_position_norm", "2"}});
                bench.addPlanner(lattice);
            }
            else if (p == "rrtstar")
                bench.addPlanner(std::make_shared<og::RRTstar>(si));
            else if (p == "rrtconnect")
                bench.addPlanner(std::make_shared<og::RRTConnect>(si));
            else if (p == "kpiece")
                bench.addPlanner(std::make_shared<og::KPIECE1>(si));
            else if (p == "bitstar")
                // OMPL 1.5.2 names its default (k-nearest) BIT* kBITstar and warns if it is called BITstar
                bench.addPlanner(std::make_shared<BITstarWithoutProgress>(si));
            else if (p == "prmstar")
                bench.addPlanner(std::make_shared<og::PRMstar>(si));
            else if (p == "fmt")
                bench.addPlanner(std::make_shared<og::FMT>(si));
        }
        const Measure measure{&scene, &oracle, scene.limits, true, vmax};
        bench.setPostRunEvent([&measure](const ob::PlannerPtr &planner, ot::Benchmark::RunProperties &run)
                              { addMetrics(measure, planner, run); });
        bench.benchmark(request(o));
        saveLog(bench, logName(o, "geometric"));
    }

    std::vector<std::string> splitList(const std::string &list)
    {
        std::vector<std::string> out;
        std::stringstream in(list);
        std::string item;
        while (std::getline(in, item, ','))
            if (!item.empty())
                out.push_back(item);
        return out;
    }

    Options parse(int argc, char **argv)
    {
        Options o;
        std::string planners, experiment = "both";
        double runs = 10.0, seed = 1.0;
        po::options_description desc("flatlattice-benchmark SCENE [options]");
        desc.add_options()("help,h", "this help")("runs", po::value<double>(&runs), "runs per planner (default 10)")(
            "time-limit", po::value<double>(&o.timeLimit), "seconds per run (default 10)")(
            "planners", po::value<std::string>(&planners),
            "comma-separated subset: lattice, lattice-hierarchical, sst, kpiece, rrt, est, pdst (kinodynamic); "
            "lattice, rrtstar, rrtconnect, kpiece, bitstar, prmstar, fmt (geometric)")(
            "seed", po::value<double>(&seed), "OMPL's random seed (default 1)")("log", po::value<std::string>(&o.log),
                                                                                "log file (default SCENE-seedK.log)")(
            "experiment", po::value<std::string>(&experiment), "kinodynamic, geometric or both (default)")(
            "memory", po::value<double>(&o.memory), "memory limit per run, MB (default 4096)")(
            "optimize", "let asymptotically optimal planners run to the time limit (default: first solution)")(
            "quiet", "no progress bar")(
            "set", po::value<std::vector<std::string>>(),
            "key=value: a LatticePlanner parameter of the kinodynamic experiment over the scene's (repeatable)");
        po::options_description hidden;
        hidden.add_options()("scene", po::value<std::string>(&o.scene));
        po::options_description all;
        all.add(desc).add(hidden);
        po::positional_options_description positional;
        positional.add("scene", 1);
        po::variables_map vm;
        try
        {
            po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
            po::notify(vm);
        }
        catch (const po::error &e)
        {
            throw UsageError(e.what());
        }
        if (vm.count("help"))
        {
            std::cout << desc << "\n";
            std::exit(0);
        }
        if (o.scene.empty())
            throw UsageError("no scene file given (flatlattice-benchmark SCENE [options]; --help)");
        if (!(runs >= 1.0 && runs <= 1e6 && runs == std::floor(runs)))
            throw UsageError("--runs must be a whole number in 1..1000000 (got " + text(runs) + ")");
        o.runs = static_cast<unsigned int>(runs);
        if (!(seed >= 1.0 && seed <= 4294967295.0 && seed == std::floor(seed)))
            throw UsageError("--seed must be a whole number in 1..4294967295 (got " + text(seed) + ")");
        o.seed = static_cast<unsigned int>(seed);
        if (!(std::isfinite(o.timeLimit) && o.timeLimit > 0.0))
            throw UsageError("--time-limit must be finite and > 0 (got " + text(o.timeLimit) + ")");
        if (!(std::isfinite(o.memory) && o.memory > 0.0))
            throw UsageError("--memory must be finite and > 0 (got " + text(o.memory) + ")");
        if (experiment == "kinodynamic")
            o.geometric = false;
        else if (experiment == "geometric")
            o.kinodynamic = false;
        else if (experiment != "both")
            throw UsageError("--experiment must be kinodynamic, geometric or both (got '" + experiment + "')");
        o.planners = splitList(planners);
        if (vm.count("planners") && o.planners.empty())
            throw UsageError("--planners is empty");
        for (const std::string &p : o.planners)
        {
            const bool known =
                std::find(kKinodynamicPlanners.begin(), kKinodynamicPlanners.end(), p) != kKinodynamicPlanners.end() ||
                std::find(kGeometricPlanners.begin(), kGeometricPlanners.end(), p) != kGeometricPlanners.end();
            if (!known)
                throw UsageError("unknown planner '" + p + "' in --planners (--help lists them)");
        }
        auto any = [&](const std::vector<std::string> &names)
        { return std::any_of(names.begin(), names.end(), [&](const std::string &p) { return wanted(o, p); }); };
        o.kinodynamic = o.kinodynamic && any(kKinodynamicPlanners);
        o.geometric = o.geometric && any(kGeometricPlanners);
        if (!o.kinodynamic && !o.geometric)
            throw UsageError("none of the --planners belongs to the --experiment chosen");
        if (vm.count("set"))
            for (const std::string &kv : vm["set"].as<std::vector<std::string>>())
            {
                const auto eq = kv.find('=');
                if (eq == std::string::npos || eq == 0 || eq + 1 == kv.size())
                    throw UsageError("--set needs key=value (got '" + kv + "')");
                o.overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
            }
        o.optimize = vm.count("optimize") > 0;
        o.quiet = vm.count("quiet") > 0;
        for (const char *experimentName : {"kinodynamic", "geometric"})
        {
            if ((experimentName[0] == 'k' && !o.kinodynamic) || (experimentName[0] == 'g' && !o.geometric))
                continue;
            const fs::path dir = fs::absolute(logName(o, experimentName)).parent_path();
            if (!fs::is_directory(dir) || ::access(dir.c_str(), W_OK) != 0)
                throw UsageError("cannot write the log into '" + dir.string() + "'");
        }
        return o;
    }
}  // namespace

int main(int argc, char **argv)
{
    Options o;
    flatlattice::Scene scene;
    try
    {
        o = parse(argc, argv);
        // OMPL's generators all derive from this seed; set before any of them exists
        ompl::RNG::setSeed(o.seed);
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        scene = flatlattice::Scene::load(o.scene);
        // the scene must be plannable as such (start, goal, parameters): the same checks as
        // flatlattice-plan, one message for the first problem
        (void)flatlattice::makeScenePlanning(scene, "", o.overrides);
    }
    catch (const UsageError &e)
    {
        std::cerr << "flatlattice-benchmark: " << e.what() << "\n";
        return 2;
    }
    catch (const std::exception &e)
    {
        std::cerr << "flatlattice-benchmark: " << e.what() << "\n";
        return 2;
    }
    const flatlattice::DenseMotionOracle oracle(bodyOf(scene), scene.obstacles, scene.grid);
    if (o.kinodynamic)
        runKinodynamic(o, scene, oracle);
    if (o.geometric)
        runGeometric(o, scene, oracle);
    return 0;
}
