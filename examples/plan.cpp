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
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
namespace ob = ompl::base;
namespace po = boost::program_options;
using Clock = std::chrono::steady_clock;

namespace
{
    constexpr double kPi = 3.14159265358979323846;
    /// Most cloud points and mesh triangles written for the pictures (a uniform subsample).
    constexpr std::size_t kMaxPlotPoints = 20000;
    /// Time limits above this many seconds (116 days) mean "no limit" and are clamped to it.
    constexpr double kMaxTimeLimit = 1e7;
    /// Bounds of --sample-dt, seconds, as the message states (the finest keeps a CSV of a 100-s
    /// flight at 10^6 rows).
    constexpr double kMinSampleDt = 1e-4;
    constexpr double kMaxSampleDt = 10.0;

    /// Bad input: exit code 2, one message.
    struct UsageError : std::runtime_error
    {
        using std::runtime_error::runtime_error;
    };

    double since(Clock::time_point t0)
    {
        return std::chrono::duration<double>(Clock::now() - t0).count();
    }

    /// A file shipped with flatlattice: `share/flatlattice/<relative>` beside the binary's `bin/`
    /// (installed, or the build tree's links). @throws UsageError naming the path looked at.
    std::string shipped(const std::string &relative)
    {
        std::error_code ec;
        const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
        if (ec)
            throw UsageError("cannot locate this program (/proc/self/exe) to find its " + relative);
        const fs::path candidate = (exe.parent_path() / ".." / "share" / "flatlattice" / relative).lexically_normal();
        if (!fs::exists(candidate, ec))
            throw UsageError("the bundled " + relative + " is missing: " + candidate.string());
        return candidate.string();
    }

    /// Runs `argv` (argv[0] an absolute path) without a shell, so no character of an argument is
    /// interpreted, and waits for it. Returns "" on exit status 0, else what happened.
    std::string runProgram(const std::vector<std::string> &argv)
    {
        std::vector<char *> args;
        for (const auto &a : argv)
            args.push_back(const_cast<char *>(a.c_str()));
        args.push_back(nullptr);
        pid_t pid = 0;
        if (const int err = ::posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ); err != 0)
            return std::string("could not start (") + std::strerror(err) + ")";
        int status = 0;
        while (::waitpid(pid, &status, 0) < 0)
            if (errno != EINTR)
                return std::string("could not be waited for (") + std::strerror(errno) + ")";
        if (WIFEXITED(status))
            return WEXITSTATUS(status) == 0 ? "" : "exited with status " + std::to_string(WEXITSTATUS(status));
        return "ended by signal " + std::to_string(WTERMSIG(status));
    }

    /// Every file a run may leave in the output folder. A run replaces the whole set: the files
    /// of an earlier run that this one does not write are removed, so the folder never mixes runs.
    const std::vector<std::string> kOutputs{"trajectory.csv", "trajectory.json", "summary.json",
                                            "scene.json",     "view3d.png",      "top.png",
                                            "side.png",       "profiles.png",    "view.html"};

    /// Checks, before planning, that `dir` can take the outputs: it is (or becomes) a writable
    /// folder, no output name in it is anything but a regular file, and none of them is the scene
    /// being read. @throws UsageError naming the path
    void prepareOutputFolder(const fs::path &dir, const std::string &scenePath)
    {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec || !fs::is_directory(dir))
            throw UsageError("--out " + dir.string() + " is not a folder that can be made (" +
                             (ec ? ec.message() : std::string("not a directory")) + ")");
        const fs::path scene = fs::weakly_canonical(scenePath, ec);
        for (const auto &name : kOutputs)
        {
            const fs::path target = dir / name;
            const auto status = fs::symlink_status(target, ec);
            if (!fs::exists(status))
                continue;
            if (!fs::is_regular_file(status))
                throw UsageError("--out: " + target.string() + " exists and is not a regular file");
            if (fs::equivalent(target, scene, ec))
                throw UsageError("--out: the outputs would overwrite the scene " + scenePath);
        }
        std::string probe = (dir / ".flatlattice-plan-probe.XXXXXX").string();
        const int fd = ::mkstemp(probe.data());
        if (fd < 0)
            throw UsageError("--out " + dir.string() + " is not writable (" + std::strerror(errno) + ")");
        ::close(fd);
        ::unlink(probe.c_str());
    }

    /// The outputs of one run, written into a fresh hidden folder inside the output folder and
    /// moved into place only when all of them are complete. On any failure, and when it is
    /// destroyed uncommitted, the hidden folder and everything in it are removed.
    class OutputSet
    {
    public:
        explicit OutputSet(fs::path dir) : dir_(std::move(dir))
        {
            std::string name = (dir_ / ".flatlattice-plan.XXXXXX").string();
            if (::mkdtemp(name.data()) == nullptr)
                throw std::runtime_error("cannot write into " + dir_.string() + " (" + std::strerror(errno) + ")");
            staging_ = name;
        }
        ~OutputSet()
        {
            std::error_code ec;
            fs::remove_all(staging_, ec);
        }
        OutputSet(const OutputSet &) = delete;
        OutputSet &operator=(const OutputSet &) = delete;

        const fs::path &staging() const { return staging_; }

        void write(const std::string &name, const std::string &content)
        {
            const fs::path path = staging_ / name;
            std::ofstream out(path, std::ios::binary | std::ios::trunc);
            if (!out || !out.write(content.data(), static_cast<std::streamsize>(content.size())) || !out.flush())
                throw std::runtime_error("cannot write " + (dir_ / name).string() + " (" + std::strerror(errno) + ")");
            out.close();
            if (!out)
                throw std::runtime_error("cannot write " + (dir_ / name).string() + " (" + std::strerror(errno) + ")");
        }

        /// Forgets the outputs with this extension written so far (a drawing script that failed
        /// may have left some).
        void drop(const std::string &extension)
        {
            std::error_code ec;
            for (const auto &name : kOutputs)
                if (fs::path(name).extension() == extension)
                    fs::remove(staging_ / name, ec);
        }

        /// Moves the run's files into the output folder and removes the earlier run's others.
        void commit()
        {
            for (const auto &name : kOutputs)
            {
                const fs::path from = staging_ / name, to = dir_ / name;
                std::error_code ec;
                if (fs::exists(from, ec))
                    fs::rename(from, to);
                else
                    fs::remove(to, ec);
            }
        }

    private:
        fs::path dir_;
        fs::path staging_;
    };

    /// Holds off SIGINT, SIGTERM and SIGHUP while it lives, so the output set is written or
    /// removed as a whole; a signal that arrives meanwhile takes effect when it ends.
    class HoldSignals
    {
    public:
        HoldSignals()
        {
            sigset_t set;
            sigemptyset(&set);
            for (const int sig : {SIGINT, SIGTERM, SIGHUP})
                sigaddset(&set, sig);
            ::sigprocmask(SIG_BLOCK, &set, &previous_);
        }
        ~HoldSignals() { ::sigprocmask(SIG_SETMASK, &previous_, nullptr); }
        HoldSignals(const HoldSignals &) = delete;
        HoldSignals &operator=(const HoldSignals &) = delete;

    private:
        sigset_t previous_;
    };

    nlohmann::json vec(const flatlattice::Vec3 &v, unsigned int dim)
    {
        nlohmann::json a = nlohmann::json::array();
        for (unsigned int i = 0; i < dim; ++i)
            a.push_back(v[static_cast<int>(i)]);
        return a;
    }

    /// What the drawing scripts need: bounds, obstacles, body, start and goal, and the limits with
    /// the norm they bound ("inf": each axis, "2": the vector's length).
    nlohmann::json sceneForPlots(const flatlattice::Scene &scene)
    {
        nlohmann::json j;
        j["dim"] = scene.dim;
        j["order"] = scene.order;
        j["limits"] = {{"velocity", scene.limits.velocity},
                       {"acceleration", scene.limits.acceleration},
                       {"jerk", scene.limits.jerk},
                       {"norm", scene.limitNorm == flatlattice::LimitNorm::Infinity ? "inf" : "2"}};
        // the flight limits the scene sets (thrust m/s^2, tilt degrees, body rate rad/s)
        if (scene.thrustMin > 0.0)
            j["limits"]["thrust_min"] = scene.thrustMin;
        if (std::isfinite(scene.thrustMax))
            j["limits"]["thrust_max"] = scene.thrustMax;
        if (std::isfinite(scene.tiltMax))
            j["limits"]["tilt_max"] = scene.tiltMax;
        if (std::isfinite(scene.bodyRateMax))
            j["limits"]["body_rate_max"] = scene.bodyRateMax;
        j["bounds"] = {{"min", vec(scene.boundsLow, 3)}, {"max", vec(scene.boundsHigh, 3)}};
        j["start"] = vec(scene.start.p(), 3);
        j["goal"] = vec(scene.goal, 3);
        j["goal_tolerance"] = scene.goalTolerance;
        if (scene.hasBody)
        {
            // every body as its parts (one at the centre for an ellipsoid), offsets in the body frame
            nlohmann::json parts = nlohmann::json::array();
            const flatlattice::CompoundBody body = scene.compoundBody();
            for (const flatlattice::BodyPart &part : body.parts())
                parts.push_back({{"radius", part.shape.radius()},
                                 {"half_height", part.shape.halfHeight()},
                                 {"offset", vec(part.offset, 3)}});
            j["body"] = {{"radius", scene.bodyRadius},
                         {"half_height", scene.bodyHalfHeight},
                         {"compound", !scene.bodyParts.empty()},
                         {"parts", parts}};
        }
        nlohmann::json shapes = nlohmann::json::array();
        for (const auto &o : scene.obstacleEntries)
            if (o.kind == "box" || o.kind == "cylinder" || o.kind == "sphere")
                shapes.push_back({{"kind", o.kind}, {"center", vec(o.center, 3)}, {"size", vec(o.size, 3)}});
        j["shapes"] = shapes;
        nlohmann::json points = nlohmann::json::array();
        const std::size_t stride = scene.cloudPoints.size() / kMaxPlotPoints + 1;
        for (std::size_t i = 0; i < scene.cloudPoints.size(); i += stride)
            points.push_back(vec(scene.cloudPoints[i], 3));
        j["points"] = points;
        nlohmann::json triangles = nlohmann::json::array();
        const std::size_t nt = scene.meshTriangles.size() / 3;
        const std::size_t tstride = nt / kMaxPlotPoints + 1;
        for (std::size_t t = 0; t < nt; t += tstride)
            triangles.push_back({vec(scene.meshTriangles[3 * t], 3), vec(scene.meshTriangles[3 * t + 1], 3),
                                 vec(scene.meshTriangles[3 * t + 2], 3)});
        j["triangles"] = triangles;
        nlohmann::json cells = nlohmann::json::array();
        if (scene.grid)
        {
            const auto &g = *scene.grid;
            for (int y = 0; y < g.cells().y(); ++y)
                for (int x = 0; x < g.cells().x(); ++x)
                {
                    const flatlattice::Vec3 c = g.origin() + flatlattice::Vec3(x + 0.5, y + 0.5, 0.0) * g.resolution();
                    if (g.blocked(c))
                        cells.push_back({c.x(), c.y()});
                }
            j["grid_resolution"] = g.resolution();
        }
        j["cells"] = cells;
        return j;
    }

    /// Prints `what()` on stderr every two seconds while it lives: progress of long work only
    /// (a quick run, or bad input, prints nothing).
    class Ticker
    {
    public:
        explicit Ticker(std::function<std::string()> what) : what_(std::move(what)), thread_([this] { run(); }) {}
        ~Ticker()
        {
            {
                std::lock_guard<std::mutex> lock(mutex_);
                done_ = true;
            }
            wake_.notify_all();
            thread_.join();
        }
        Ticker(const Ticker &) = delete;
        Ticker &operator=(const Ticker &) = delete;

    private:
        void run()
        {
            std::unique_lock<std::mutex> lock(mutex_);
            while (!wake_.wait_for(lock, std::chrono::seconds(2), [this] { return done_; }))
                std::fprintf(stderr, "flatlattice-plan: %s\n", what_().c_str());
        }
        std::function<std::string()> what_;
        std::mutex mutex_;
        std::condition_variable wake_;
        bool done_ = false;
        std::thread thread_;  // last: starts once the rest is ready
    };

    std::string shortNumber(double v)
    {
        char text[32];
        std::snprintf(text, sizeof text, "%g", v);
        return text;
    }

    std::string seconds(double s)
    {
        char text[32];
        std::snprintf(text, sizeof text, "%.0f s", s);
        return text;
    }

    std::vector<std::pair<std::string, std::string>> parseSets(const std::vector<std::string> &sets)
    {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto &s : sets)
        {
            const auto eq = s.find('=');
            if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
                throw UsageError("--set needs key=value (got '" + s + "')");
            out.emplace_back(s.substr(0, eq), s.substr(eq + 1));
        }
        return out;
    }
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
        po::variables_map vm;
        try
        {
            po::store(po::command_line_parser(argc, argv).options(options).positional(positional).run(), vm);
            po::notify(vm);
        }
        catch (const po::error &e)
        {
            throw UsageError(e.what());
        }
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
            const Ticker loading([&] { return "loading " + scenePath + " for " + seconds(since(t0)); });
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
        prepareOutputFolder(outDir, scenePath);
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
            const Ticker planningTicker(
                [&]
                {
                    std::string line = "planning for " + seconds(since(t1));
                    for (const std::string key : {"expansions INTEGER", "open states INTEGER"})
                        if (props.count(key))
                            line += ", " + key.substr(0, key.rfind(' ')) + " " + props.at(key)();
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
            summary["max_yaw_rate"] = 0.0;  // the yaw is held (not planned)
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
            OutputSet outputs(outDir);
            for (const auto &[name, content] : files)
                outputs.write(name, content);
            if (trajectory && !noPlot)
            {
                // a drawing failure is a warning: that script's files are left out, the rest is written
                const std::pair<const char *, const char *> drawers[] = {{"plot.py", ".png"}, {"view.py", ".html"}};
                for (const auto &[name, extension] : drawers)
                {
                    std::string script, why;
                    try
                    {
                        script = shipped(name);
                        why = runProgram({"/usr/bin/python3", script, outputs.staging().string()});
                    }
                    catch (const std::exception &e)
                    {
                        why = e.what();
                    }
                    if (!why.empty())
                    {
                        outputs.drop(extension);
                        std::fprintf(stderr,
                                     "flatlattice-plan: warning: %s could not be drawn (/usr/bin/python3 %s: %s)\n",
                                     extension == std::string(".png") ? "the pictures" : "the 3-D page (view.html)",
                                     script.c_str(), why.c_str());
                    }
                }
            }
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
