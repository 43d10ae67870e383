// flatlattice-benchmark: LatticePlanner against OMPL's planners on one scene, with
// ompl::tools::Benchmark, writing OMPL benchmark logs (doc/benchmarks.md).
//
//   flatlattice-benchmark SCENE [--runs N] [--time-limit S] [--planners a,b,...] [--seed K]
//                         [--log FILE] [--experiment kinodynamic|geometric|both] [--memory MB]
//                         [--optimize] [--set key=value]... [--quiet]
//
// Two experiments:
//   kinodynamic  ompl::control::SimpleSetup on the scene's FlatStateSpace (the scene's order, its
//                p, v, a..., and the yaw when the scene plans it) with the lattice's input bounds
//                as a RealVectorControlSpace (the yaw rate within yaw_rate_max last, with yaw), the
//                exact FlatStatePropagator, the scene's validity checker, the same FlatGoalRegion.
//                Planners: lattice, lattice-hierarchical, sst, kpiece, rrt, est, pdst.
//   geometric    ompl::geometric::SimpleSetup on position (the body at hover attitude), same bounds,
//                checker and goal. Planners: lattice (velocity order), rrtstar, rrtconnect, kpiece,
//                bitstar, prmstar, fmt. No path simplification. Scenes that plan the yaw are
//                refused here (position only).
// Every run gets the columns of flatlattice::measureMotion (control effort, trajectory duration,
// max tilt, max speed, dense collision free, limits respected), and kinodynamic runs the exact
// flight extrema (min thrust, max thrust, max body rate at jerk and above) and whether they keep
// the scene's thrust, tilt and body-rate limits (flight limits respected; with the yaw planned,
// also max yaw rate and, with the heading constraint, max heading error, every millisecond, which
// count there); LatticePlanner also logs its expansions. The scene's thrust and tilt limits and its
// heading constraint reach OMPL's planners through the validity checker, at their states; the
// body rate, a function of the control, does not; the yaw rate is their controls' bound.
//
// Bounds: --runs 1..1000000, --seed 1..4294967295 (whole numbers), --time-limit > 0 and at most
// 1e6 s (OMPL's deadline, now + the limit in nanoseconds, overflows a little above 9e9 s),
// --memory 1..1e9 MB (OMPL converts it to bytes in an unsigned integer).
//
// Exit status: 0 logs written; 2 bad input or a failure (one message on stderr, nothing written:
// no log, no temporary). Every log target (FILE, or the two names derived from it) is checked
// before the campaign: it must be a regular file or not exist (a directory, a device, a FIFO, a
// socket or a symlink to one is refused), in an existing folder where a file can be created (tried
// with the log's temporary name). The logs are written only at the end, under temporary names
// renamed onto the targets; SIGINT, SIGTERM, SIGHUP and SIGQUIT remove the temporaries and then
// end the program as the signal would.
#include <flatlattice/core/FlightLimits.h>
#include <flatlattice/io/Scene.h>
#include <flatlattice/ompl/FlatGoal.h>
#include <flatlattice/ompl/FlatStatePropagator.h>
#include <flatlattice/planner/LatticePlanner.h>
#include "MotionMetrics.h"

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

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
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
    constexpr double kPi = 3.14159265358979323846;

    /// Bad input: exit code 2, one message.
    struct UsageError : std::runtime_error
    {
        using std::runtime_error::runtime_error;
    };

    /// Beyond these OMPL's Benchmark misbehaves: its deadline (now + the time limit, in
    /// nanoseconds of a 64-bit clock) overflows a little above 9e9 s and every run ends at once; the
    /// memory limit is converted to bytes in an unsigned integer (and added to the memory in use).
    constexpr double kMaxTimeLimit = 1e6;                 // seconds, about 11.6 days per run
    constexpr double kMinMemory = 1.0, kMaxMemory = 1e9;  // MB
    constexpr double kMaxRuns = 1e6;
    constexpr double kMaxSeed = 4294967295.0;
    /// The kinodynamic propagation step is tau / n; more steps than this per primitive is refused.
    constexpr double kMaxPropagationSteps = 1e6;

    /// Input quoted in a message: at most `limit` bytes, control bytes shown as '?'.
    std::string shown(const std::string &text, std::size_t limit = 200)
    {
        std::string out;
        for (std::size_t i = 0; i < text.size() && i < limit; ++i)
        {
            const auto c = static_cast<unsigned char>(text[i]);
            out.push_back(c < 0x20 || c == 0x7f ? '?' : text[i]);
        }
        if (text.size() > limit)
            out += "... (" + std::to_string(text.size()) + " bytes)";
        return out;
    }

    /// The one message line: control bytes (a newline in a path or a value) shown as '?'.
    std::string oneLine(const std::string &text)
    {
        return shown(text, 4000);
    }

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
        return scene.compoundBody().minSemiAxis();
    }

    std::optional<flatlattice::CompoundBody> bodyOf(const flatlattice::Scene &scene)
    {
        if (!scene.hasBody)
            return std::nullopt;
        return scene.compoundBody();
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
        run["max tilt REAL"] = text(metrics.maxTilt * 180.0 / kPi);
        run["max speed REAL"] = text(metrics.maxSpeed);
        run["dense collision free BOOLEAN"] = metrics.collisionFree ? "1" : "0";
        run["limits respected BOOLEAN"] = metrics.limitsRespected ? "1" : "0";
        if (!m.geometric)
        {
            // the scene's thrust, tilt and body-rate limits, exact along every primitive (OMPL's
            // planners are held to thrust and tilt at their states only, through the checker)
            const flatlattice::Scene &scene = *m.scene;
            const flatlattice::FlightExtrema flight = flatlattice::flightExtrema(*trajectory);
            const double slack = flatlattice::kFlightLimitSlack;
            const bool rateOk = !flight.attitudeContinuous || flight.maxBodyRate <= scene.bodyRateMax * (1.0 + slack);
            const bool flightOk = flight.minThrust >= scene.thrustMin * (1.0 - slack) &&
                                  flight.maxThrust <= scene.thrustMax * (1.0 + slack) &&
                                  flight.maxTilt * 180.0 / kPi <= scene.tiltMax * (1.0 + slack) && rateOk;
            run["min thrust REAL"] = text(flight.minThrust);
            run["max thrust REAL"] = text(flight.maxThrust);
            if (flight.attitudeContinuous)
                run["max body rate REAL"] = text(flight.maxBodyRate);
            bool yawOk = true;
            if (scene.planYaw)
            {
                // the yaw rate exact per primitive (the controls' bound holds it for OMPL's
                // planners), the heading every millisecond (OMPL's planners are held to it at their
                // states only)
                const double yawRate = trajectory->maxYawRate();
                const double heading =
                    std::isfinite(scene.fovHalfAngle)
                        ? flatlattice::sampleFlight(*trajectory, 1e-3, scene.fovMinSpeed).maxHeadingErrorDeg
                        : 0.0;
                yawOk = yawRate <= scene.yawRateMax * (1.0 + slack) && heading <= scene.fovHalfAngle * (1.0 + slack);
                run["max yaw rate REAL"] = text(yawRate);
                if (std::isfinite(scene.fovHalfAngle))
                    run["max heading error REAL"] = text(heading);
            }
            run["flight limits respected BOOLEAN"] = flightOk && yawOk ? "1" : "0";
        }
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

    /// One log to write: where, and the temporary it is written to first (beside it, so that the
    /// rename stays on one file system).
    struct LogTarget
    {
        std::string experiment;
        fs::path path;
        fs::path temporary;
    };

    // The temporaries, for the signal handler: plain buffers filled before the campaign, since a
    // handler may only call async-signal-safe functions (unlink, raise) and touch no std::string.
    constexpr std::size_t kMaxTemporaryPath = 4096;
    char gTemporaries[2][kMaxTemporaryPath];
    volatile std::sig_atomic_t gTemporaryCount = 0;
    constexpr int kFatalSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

    void removeTemporariesAndDie(int sig)
    {
        for (std::sig_atomic_t i = 0; i < gTemporaryCount; ++i)
            ::unlink(gTemporaries[i]);
        // SA_RESETHAND restored the default action: end the program as the signal would
        ::raise(sig);
    }

    /// Registers the temporaries with the handler and installs it (a signal the caller ignores,
    /// such as SIGHUP under nohup, stays ignored).
    void installSignalHandlers(const std::vector<LogTarget> &targets)
    {
        std::sig_atomic_t count = 0;
        for (const LogTarget &t : targets)
        {
            const std::string path = t.temporary.string();
            if (path.size() >= kMaxTemporaryPath)
                throw UsageError("the log path '" + shown(t.path.string()) + "' is too long");
            std::memcpy(gTemporaries[count], path.c_str(), path.size() + 1);
            ++count;
        }
        gTemporaryCount = count;
        for (const int sig : kFatalSignals)
        {
            struct sigaction old
            {
            };
            if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN)
                continue;
            struct sigaction action
            {
            };
            action.sa_handler = removeTemporariesAndDie;
            sigemptyset(&action.sa_mask);
            action.sa_flags = SA_RESETHAND;
            ::sigaction(sig, &action, nullptr);
        }
    }

    /// Blocks the fatal signals in this thread while alive (the renames of the logs: a signal then
    /// ends the program after them, not between them).
    class SignalBlock
    {
    public:
        SignalBlock()
        {
            sigset_t set;
            sigemptyset(&set);
            for (const int sig : kFatalSignals)
                sigaddset(&set, sig);
            ::pthread_sigmask(SIG_BLOCK, &set, &old_);
        }
        ~SignalBlock() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
        SignalBlock(const SignalBlock &) = delete;
        SignalBlock &operator=(const SignalBlock &) = delete;

    private:
        sigset_t old_;
    };

    /// OMPL's messages while an experiment is set up, held back: passed on to the handler in use
    /// before when the setup succeeds (release), dropped when it throws, so that refused input
    /// prints one line only. The previous handler is restored by pointer (restorePreviousOutputHandler
    /// would swap in whatever a nested capture left behind).
    class HeldOmplOutput : public ompl::msg::OutputHandler
    {
    public:
        HeldOmplOutput() : previous_(ompl::msg::getOutputHandler()) { ompl::msg::useOutputHandler(this); }
        ~HeldOmplOutput() override
        {
            if (!released_)
                ompl::msg::useOutputHandler(previous_);
        }
        HeldOmplOutput(const HeldOmplOutput &) = delete;
        HeldOmplOutput &operator=(const HeldOmplOutput &) = delete;

        void log(const std::string &text, ompl::msg::LogLevel level, const char *filename, int line) override
        {
            held_.push_back({text, level, filename ? filename : "", line});
        }

        void release()
        {
            if (released_)
                return;
            released_ = true;
            ompl::msg::useOutputHandler(previous_);
            if (previous_)
                for (const Message &m : held_)
                    previous_->log(m.text, m.level, m.file.c_str(), m.line);
            held_.clear();
        }

    private:
        struct Message
        {
            std::string text;
            ompl::msg::LogLevel level;
            std::string file;
            int line;
        };
        ompl::msg::OutputHandler *previous_;
        std::vector<Message> held_;
        bool released_ = false;
    };

    /// The kind of a file that is neither a regular file nor missing, for a message.
    std::string kindOf(fs::file_type type)
    {
        switch (type)
        {
            case fs::file_type::directory:
                return "a directory";
            case fs::file_type::character:
                return "a character device";
            case fs::file_type::block:
                return "a block device";
            case fs::file_type::fifo:
                return "a FIFO";
            case fs::file_type::socket:
                return "a socket";
            default:
                return "not a regular file";
        }
    }

    /// The target must be missing or a regular file (status follows symlinks: a symlink to a
    /// directory or a device is refused too) in an existing folder.
    void checkLogTarget(const fs::path &target)
    {
        const std::string what = "the log '" + shown(target.string()) + "'";
        std::error_code ec;
        const fs::file_status st = fs::status(target, ec);
        if (st.type() == fs::file_type::none || st.type() == fs::file_type::unknown)
            throw UsageError("cannot write " + what + ": " + (ec ? ec.message() : "unknown file type"));
        if (st.type() != fs::file_type::not_found && st.type() != fs::file_type::regular)
            throw UsageError(what + " is " + kindOf(st.type()) + ", not a regular file");
        const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
        const fs::file_status ds = fs::status(dir, ec);
        if (ds.type() == fs::file_type::not_found)
            throw UsageError("cannot write " + what + ": the folder '" + shown(dir.string()) + "' does not exist");
        if (ds.type() != fs::file_type::directory)
            throw UsageError("cannot write " + what + ": '" + shown(dir.string()) + "' is not a folder");
    }

    /// The log targets of the experiments that run, checked (nothing created yet).
    std::vector<LogTarget> logTargets(const Options &o)
    {
        // "DIR/", "." or "..": a folder (the names derived for two experiments would be "DIR/-geometric")
        const std::string given = fs::path(o.log).filename().string();
        if (!o.log.empty() && (given.empty() || given == "." || given == ".."))
            throw UsageError("--log '" + shown(o.log) + "' names a folder, not a file");
        std::vector<LogTarget> out;
        for (const char *experiment : {"kinodynamic", "geometric"})
        {
            if ((experiment[0] == 'k' && !o.kinodynamic) || (experiment[0] == 'g' && !o.geometric))
                continue;
            const fs::path target(logName(o, experiment));
            const std::string file = target.filename().string();
            checkLogTarget(target);
            out.push_back(
                {experiment, target, target.parent_path() / ("." + file + ".tmp" + std::to_string(::getpid()))});
        }
        return out;
    }

    /// Creates `path` exclusively (O_EXCL: never a file that exists, nor through a symlink).
    int createExclusively(const fs::path &path)
    {
        int fd;
        do
            fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
        while (fd < 0 && errno == EINTR);
        return fd;
    }

    /// The folder must take a new file: create and remove the log's temporary, before the campaign.
    void probeLogTarget(const LogTarget &t)
    {
        const int fd = createExclusively(t.temporary);
        if (fd < 0)
        {
            const int error = errno;
            throw UsageError("cannot write the log '" + shown(t.path.string()) + "': cannot create '" +
                             shown(t.temporary.string()) + "': " + std::strerror(error));
        }
        ::close(fd);
        ::unlink(t.temporary.c_str());
    }

    /// A log's temporary: created, written in full, synced; removed when it goes out of scope
    /// unless it was renamed onto its target (commit).
    class Temporary
    {
    public:
        Temporary(const LogTarget &target, const std::string &text) : target_(target)
        {
            const int fd = createExclusively(target_.temporary);
            if (fd < 0)
            {
                const int error = errno;
                fail(error, "cannot create '" + shown(target_.temporary.string()) + "'");
            }
            live_ = true;
            const char *data = text.data();
            std::size_t left = text.size();
            while (left > 0)
            {
                const ssize_t n = ::write(fd, data, left);
                if (n < 0 && errno == EINTR)
                    continue;
                if (n <= 0)
                {
                    const int error = n < 0 ? errno : EIO;
                    ::close(fd);
                    fail(error, "cannot write '" + shown(target_.temporary.string()) + "'");
                }
                data += n;
                left -= static_cast<std::size_t>(n);
            }
            if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS)
            {
                const int error = errno;
                ::close(fd);
                fail(error, "cannot sync '" + shown(target_.temporary.string()) + "'");
            }
            if (::close(fd) != 0)
            {
                const int error = errno;
                fail(error, "cannot close '" + shown(target_.temporary.string()) + "'");
            }
        }
        ~Temporary()
        {
            if (live_)
                ::unlink(target_.temporary.c_str());
        }
        Temporary(const Temporary &) = delete;
        Temporary &operator=(const Temporary &) = delete;

        /// Renames the temporary onto the target.
        void commit()
        {
            if (::rename(target_.temporary.c_str(), target_.path.c_str()) != 0)
            {
                const int error = errno;
                fail(error, "cannot rename '" + shown(target_.temporary.string()) + "' to it");
            }
            live_ = false;
        }

    private:
        /// Throws; the temporary is removed here, since a constructor that throws runs no destructor.
        [[noreturn]] void fail(int error, const std::string &what)
        {
            if (live_)
                ::unlink(target_.temporary.c_str());
            live_ = false;
            throw std::runtime_error("cannot write the log '" + shown(target_.path.string()) + "': " + what + ": " +
                                     std::strerror(error) + "; no log written");
        }

        const LogTarget &target_;
        bool live_ = false;
    };

    /// Writes every log under its temporary name, checks the targets again (they may have changed
    /// during the campaign) and renames the temporaries onto them: all logs or none (a failed rename
    /// removes the logs renamed before it).
    void writeLogs(const std::vector<LogTarget> &targets, const std::vector<std::string> &texts)
    {
        std::vector<std::unique_ptr<Temporary>> temporaries;
        for (std::size_t i = 0; i < targets.size(); ++i)
            temporaries.push_back(std::make_unique<Temporary>(targets[i], texts[i]));
        for (const LogTarget &t : targets)
            checkLogTarget(t.path);
        {
            const SignalBlock block;
            for (std::size_t i = 0; i < targets.size(); ++i)
            {
                try
                {
                    temporaries[i]->commit();
                }
                catch (...)
                {
                    for (std::size_t j = 0; j < i; ++j)
                        ::unlink(targets[j].path.c_str());
                    throw;
                }
            }
        }
        for (const LogTarget &t : targets)
            std::cout << "flatlattice-benchmark: wrote " << t.path.string() << "\n";
    }

    /// The log's text (OMPL's format), kept until every experiment has run.
    std::string logText(const ot::Benchmark &bench)
    {
        std::ostringstream out;
        if (!bench.saveResultsToStream(out))
            throw std::runtime_error("the experiment has no results to write; no log written");
        return out.str();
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
        // (--set reaches the kinodynamic lattice only; the geometric one has the planner's defaults)
        std::string settings;
        for (const auto &[key, value] : o.overrides)
            settings += (settings.empty() ? "" : " ") + key + "=" + value;
        if (experiment == "geometric")
            settings = "defaults";
        bench.addExperimentParameter("lattice settings", "VARCHAR(256)", settings.empty() ? "scene" : settings);
    }

    /// The geometric lattice's tau: 2 goal tolerance / v_max (see runGeometric). Refused when it is
    /// not a normal positive double: a goal tolerance so small that the quotient underflows (4.9e-324
    /// gives 0) or so large that it overflows.
    double geometricLatticeTau(const flatlattice::Scene &scene)
    {
        const double vmax = scene.limits.velocity;
        const double tau = 2.0 * scene.goalTolerance / vmax;
        if (!(std::isnormal(tau) && tau > 0.0))
            throw UsageError("scene '" + shown(scene.path) + "': the goal tolerance " + text(scene.goalTolerance) +
                             " is too " + (tau > 1.0 ? "large" : "small") +
                             " for the geometric experiment's lattice: its tau = 2 x goal tolerance / v_max (" +
                             text(vmax) + ") is " + text(tau) +
                             (tau > 1.0 ? ", not finite" : ", below the smallest normal double (2.2e-308)"));
        return tau;
    }

    /// The geometric lattice: velocity control on position, the scene's settings with speeds in
    /// place of the scene's inputs (its order's inputs are accelerations or jerks): 5 speeds per axis
    /// up to v_max, and tau = 2 tolerance / v_max, so that the lattice's positions are at most the
    /// goal tolerance apart per axis and one lies in the goal ball. The scene's epsilon and anytime
    /// setting are its kinodynamic lattice's: this one has the planner's defaults, as a user who
    /// plans paths with it would (the first solution, at the default epsilon, in first-solution
    /// runs: the objective's threshold stops the anytime search there; with --optimize it refines
    /// down to epsilon 1). The scene's other search settings (rho, max_expansions, ...) stay.
    void configureGeometricLattice(const flatlattice::Scene &scene, flatlattice::LatticePlanner &lattice)
    {
        const double tau = geometricLatticeTau(scene);
        const double vmax = scene.limits.velocity;
        flatlattice::Scene velocity = scene;
        velocity.order = 1;
        velocity.plannerParams.erase(std::remove_if(velocity.plannerParams.begin(), velocity.plannerParams.end(),
                                                    [](const auto &kv) {
                                                        return kv.first == "order" || kv.first == "hierarchical" ||
                                                               kv.first == "epsilon" || kv.first == "anytime";
                                                    }),
                                     velocity.plannerParams.end());
        flatlattice::configureLatticePlanner(velocity, lattice,
                                             {{"u_max", text(vmax)},
                                              {"u_max_z", text(vmax)},
                                              {"u_samples", "2"},
                                              {"v_max", text(vmax)},
                                              {"tau", text(tau)},
                                              {"goal_position_norm", "2"}});
    }

    /// The geometric experiment's motion check resolution: the check spacing as a fraction of the
    /// space's extent, which OMPL wants in [eps, 1 - eps]. A spacing beyond the extent is clamped to
    /// half the extent (finer than asked); one too small for a double's fraction is refused.
    double geometricResolution(const flatlattice::Scene &scene, const flatlattice::FlatStateSpace &space)
    {
        const double extent = space.getMaximumExtent();
        const double fraction = checkSpacing(scene) / extent;
        if (!(fraction >= 1e-9))
            throw UsageError("scene '" + shown(scene.path) + "': the motion check spacing " +
                             text(checkSpacing(scene)) + " m is too small against the bounds' extent " + text(extent) +
                             " m for the geometric experiment (a fraction of at least 1e-9 is needed)");
        return std::min(fraction, 0.5);
    }

    /// What the geometric experiment's setup could refuse, checked before any campaign runs (it
    /// runs after the kinodynamic one): nothing here draws from OMPL's random generators, so the
    /// seed gives the same runs as before.
    void checkGeometric(const Options &o, const flatlattice::Scene &scene)
    {
        auto space = std::make_shared<flatlattice::FlatStateSpace>(scene.dim, 1, scene.limits);
        space->setPositionBounds(scene.boundsLow, scene.boundsHigh);
        (void)geometricResolution(scene, *space);
        if (wanted(o, "lattice"))
        {
            flatlattice::LatticePlanner probe(std::make_shared<ob::SpaceInformation>(space));
            configureGeometricLattice(scene, probe);
        }
    }

    std::string runKinodynamic(const Options &o, const flatlattice::Scene &scene,
                               const flatlattice::DenseMotionOracle &oracle)
    {
        HeldOmplOutput held;
        // the lattice first: its settings (tau, input bounds) define the control space
        auto space = std::make_shared<flatlattice::FlatStateSpace>(scene.dim, scene.order, scene.limits, scene.planYaw);
        space->setPositionBounds(scene.boundsLow, scene.boundsHigh);
        auto probe = std::make_shared<flatlattice::LatticePlanner>(std::make_shared<ob::SpaceInformation>(space));
        flatlattice::configureLatticePlanner(scene, *probe, latticeOverrides(o));
        const double tau = probe->getTau();
        const double vmax = scene.limits.velocity;
        const double stepsNeeded = std::ceil(tau * vmax / checkSpacing(scene) - 1e-9);
        if (!(stepsNeeded <= kMaxPropagationSteps))
            throw UsageError("scene '" + shown(scene.path) + "': tau " + text(tau) + " at v_max " + text(vmax) +
                             " would need " + text(stepsNeeded) + " propagation steps of the motion check spacing " +
                             text(checkSpacing(scene)) + " m (at most " + text(kMaxPropagationSteps) + ")");
        const auto steps = static_cast<unsigned int>(std::max(1.0, stepsNeeded));
        const double step = tau / steps;
        if (!(step >= std::numeric_limits<double>::epsilon()))  // OMPL's smallest propagation step
            throw UsageError("scene '" + shown(scene.path) + "': the lattice's tau " + text(tau) +
                             " is too small: the propagation step tau / " + std::to_string(steps) + " = " + text(step) +
                             " s is below OMPL's smallest, 2.2e-16 s");
        // with the yaw planned, the controls gain the yaw rate within the lattice's yaw_rate_max
        auto csi = flatlattice::makeFlatControlSpaceInformation(space, probe->getUMax(), probe->getUMaxZ(), step, 1, 10,
                                                                scene.planYaw ? probe->settings().yawRateMax : 0.0);
        // OMPL's planners hold each control for 1 to 2 tau worth of steps
        csi->setMinMaxControlDuration(1, 2 * steps);
        oc::SimpleSetup ss(csi);
        // the heading constraint on states too: OMPL's planners meet it there (the lattice along
        // its primitives), so the start and the goal must (their placeholder yaws included)
        ss.setStateValidityChecker(flatlattice::makeSceneValidityChecker(scene, csi, true));
        ob::ScopedState<> start(space), goalState(space);
        space->setFlatState(start.get(), scene.start);
        space->setFlatState(goalState.get(), scene.goalState);
        for (const auto &[what, state] : {std::pair{"start", start.get()}, std::pair{"goal", goalState.get()}})
            if (!ss.getStateValidityChecker()->isValid(state))
                throw UsageError("scene '" + shown(scene.path) + "': the " + what +
                                 " state's heading is more than fov_half_angle off its velocity; give it a yaw "
                                 "along its velocity");
        ss.setStartState(start);
        ss.setGoal(std::make_shared<flatlattice::FlatGoalRegion>(
            csi, scene.goalState, scene.goalTolerance, scene.goalVelocityTolerance, scene.goalAccelerationTolerance,
            scene.goalYawTolerance));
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
        held.release();
        bench.benchmark(request(o));
        return logText(bench);
    }

    std::string runGeometric(const Options &o, const flatlattice::Scene &scene,
                             const flatlattice::DenseMotionOracle &oracle)
    {
        HeldOmplOutput held;
        // position only: a FlatStateSpace of order 1 is a RealVectorStateSpace of the positions that
        // registers a projection of its own (KPIECE1's identity projection aborts on a 2-D
        // RealVectorStateSpace in OMPL 1.5.2, and StateSpace::setup() would replace one registered
        // from outside)
        auto space = std::make_shared<flatlattice::FlatStateSpace>(scene.dim, 1, scene.limits);
        space->setPositionBounds(scene.boundsLow, scene.boundsHigh);
        og::SimpleSetup ss(space);
        const ob::SpaceInformationPtr &si = ss.getSpaceInformation();
        ss.setStateValidityChecker(flatlattice::makeSceneValidityChecker(scene, si));
        si->setStateValidityCheckingResolution(geometricResolution(scene, *space));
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
                auto lattice = std::make_shared<flatlattice::LatticePlanner>(si);
                configureGeometricLattice(scene, *lattice);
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
        held.release();
        bench.benchmark(request(o));
        return logText(bench);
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
        desc.add_options()("help,h", "this help")("runs", po::value<double>(&runs),
                                                  "runs per planner, 1 to 1000000 (default 10)")(
            "time-limit", po::value<double>(&o.timeLimit), "seconds per run, > 0 and at most 1e6 (default 10)")(
            "planners", po::value<std::string>(&planners),
            "comma-separated subset: lattice, lattice-hierarchical, sst, kpiece, rrt, est, pdst (kinodynamic); "
            "lattice, rrtstar, rrtconnect, kpiece, bitstar, prmstar, fmt (geometric)")(
            "seed", po::value<double>(&seed), "OMPL's random seed, 1 to 4294967295 (default 1)")(
            "log", po::value<std::string>(&o.log)->value_name("FILE"),
            "log file: a regular file or none, in an existing folder (default SCENE-seedK.log in the working "
            "folder, SCENE the scene file's name without its extension, K the seed). With one experiment the log "
            "is FILE as "
            "given; with both (the default) there are two, FILE's name with -kinodynamic and -geometric put "
            "before its last extension: --log out/run.log writes out/run-kinodynamic.log and "
            "out/run-geometric.log, --log out/run writes out/run-kinodynamic and out/run-geometric. "
            "ompl_benchmark_statistics LOG... -d DB merges logs into a database, flatlattice-report DB reports "
            "it")("experiment", po::value<std::string>(&experiment), "kinodynamic, geometric or both (default)")(
            "memory", po::value<double>(&o.memory), "memory limit per run, MB, 1 to 1e9 (default 4096)")(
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
        // numbers are read as doubles and range-checked here (program_options would wrap a negative
        // value into an unsigned type, and an integer type cannot say 1e30 or NaN)
        if (!(runs >= 1.0 && runs <= kMaxRuns && runs == std::floor(runs)))
            throw UsageError("--runs must be a whole number in 1..1000000 (got " + text(runs) + ")");
        o.runs = static_cast<unsigned int>(runs);
        if (!(seed >= 1.0 && seed <= kMaxSeed && seed == std::floor(seed)))
            throw UsageError("--seed must be a whole number in 1..4294967295 (got " + text(seed) + ")");
        o.seed = static_cast<unsigned int>(seed);
        if (!(o.timeLimit > 0.0 && o.timeLimit <= kMaxTimeLimit))
            throw UsageError("--time-limit must be > 0 and at most 1e6 seconds (got " + text(o.timeLimit) + ")");
        if (!(o.memory >= kMinMemory && o.memory <= kMaxMemory))
            throw UsageError("--memory must be in 1..1e9 MB (got " + text(o.memory) + ")");
        if (vm.count("log") && o.log.empty())
            throw UsageError("--log is empty");
        if (experiment == "kinodynamic")
            o.geometric = false;
        else if (experiment == "geometric")
            o.kinodynamic = false;
        else if (experiment != "both")
            throw UsageError("--experiment must be kinodynamic, geometric or both (got '" + shown(experiment) + "')");
        o.planners = splitList(planners);
        if (vm.count("planners") && o.planners.empty())
            throw UsageError("--planners is empty");
        for (const std::string &p : o.planners)
        {
            const bool known =
                std::find(kKinodynamicPlanners.begin(), kKinodynamicPlanners.end(), p) != kKinodynamicPlanners.end() ||
                std::find(kGeometricPlanners.begin(), kGeometricPlanners.end(), p) != kGeometricPlanners.end();
            if (!known)
                throw UsageError("unknown planner '" + shown(p) + "' in --planners (--help lists them)");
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
                    throw UsageError("--set needs key=value (got '" + shown(kv) + "')");
                o.overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
            }
        o.optimize = vm.count("optimize") > 0;
        o.quiet = vm.count("quiet") > 0;
        return o;
    }
}  // namespace

int main(int argc, char **argv)
{
    // every failure, from the command line to the last rename, ends here: one message, exit 2, and
    // nothing written (the logs exist only as temporaries until the end, removed on the way out)
    try
    {
        const Options o = parse(argc, argv);
        // the log targets before anything else runs: a directory, a device or a folder that takes
        // no file is refused now, not after the campaign
        const std::vector<LogTarget> targets = logTargets(o);
        installSignalHandlers(targets);
        for (const LogTarget &t : targets)
            probeLogTarget(t);
        // OMPL's generators all derive from this seed; set before any of them exists
        ompl::RNG::setSeed(o.seed);
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        std::optional<HeldOmplOutput> held(std::in_place);
        const flatlattice::Scene scene = flatlattice::Scene::load(o.scene);
        // the scene must be plannable as such (start, goal, parameters): the same checks as
        // flatlattice-plan, one message for the first problem; and what the geometric experiment
        // needs beyond them, before the kinodynamic campaign
        (void)flatlattice::makeScenePlanning(scene, "", o.overrides);
        if (scene.planYaw && o.geometric)
            throw std::invalid_argument("scene '" + scene.path +
                                        "' plans yaw (limits yaw_rate_max): the geometric experiment plans position "
                                        "only; run --experiment kinodynamic, whose controls hold the yaw rate");
        if (o.geometric)
            checkGeometric(o, scene);
        held->release();
        held.reset();
        const flatlattice::DenseMotionOracle oracle(bodyOf(scene), scene.obstacles, scene.grid);
        std::vector<std::string> logs;
        if (o.kinodynamic)
            logs.push_back(runKinodynamic(o, scene, oracle));
        if (o.geometric)
            logs.push_back(runGeometric(o, scene, oracle));
        writeLogs(targets, logs);
        return 0;
    }
    catch (const std::exception &e)
    {
        std::cerr << "flatlattice-benchmark: " << oneLine(e.what()) << "\n";
        return 2;
    }
    catch (...)
    {
        std::cerr << "flatlattice-benchmark: unknown error\n";
        return 2;
    }
}
