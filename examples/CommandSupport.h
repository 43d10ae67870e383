/// @file CommandSupport.h
/// @brief What the command-line tools share: bad-input errors, the bundled files beside the
/// binary, running the drawing scripts, an output folder written as a whole or not at all, the
/// scene as the drawing scripts read it, and progress lines.
#pragma once

#include <flatlattice/core/FlightLimits.h>
#include <flatlattice/core/Trajectory.h>
#include <flatlattice/io/Scene.h>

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
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace flatlattice::command
{
    namespace fs = std::filesystem;
    using Clock = std::chrono::steady_clock;

    /// Most cloud points and mesh triangles written for the pictures (a uniform subsample).
    constexpr std::size_t kMaxPlotPoints = 20000;

    /// Bad input: exit code 2, one message.
    struct UsageError : std::runtime_error
    {
        using std::runtime_error::runtime_error;
    };

    inline double since(Clock::time_point t0)
    {
        return std::chrono::duration<double>(Clock::now() - t0).count();
    }

    /// A file shipped with flatlattice: `share/flatlattice/<relative>` beside the binary's `bin/`
    /// (installed, or the build tree's links). @throws UsageError naming the path looked at.
    inline std::string shipped(const std::string &relative)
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
    inline std::string runProgram(const std::vector<std::string> &argv)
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

    /// Checks, before planning, that `dir` can take the outputs: it is (or becomes) a writable
    /// folder, no output name in it is anything but a regular file, and none of them is the scene
    /// being read. @throws UsageError naming the path
    inline void prepareOutputFolder(const fs::path &dir, const std::string &scenePath,
                                    const std::vector<std::string> &outputs, const std::string &program)
    {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec || !fs::is_directory(dir))
            throw UsageError("--out " + dir.string() + " is not a folder that can be made (" +
                             (ec ? ec.message() : std::string("not a directory")) + ")");
        const fs::path scene = fs::weakly_canonical(scenePath, ec);
        for (const auto &name : outputs)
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
        std::string probe = (dir / ("." + program + "-probe.XXXXXX")).string();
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
        OutputSet(fs::path dir, std::vector<std::string> outputs, const std::string &program)
          : dir_(std::move(dir)), outputs_(std::move(outputs))
        {
            std::string name = (dir_ / ("." + program + ".XXXXXX")).string();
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
            for (const auto &name : outputs_)
                if (fs::path(name).extension() == extension)
                    fs::remove(staging_ / name, ec);
        }

        /// Moves the run's files into the output folder and removes the earlier run's others.
        void commit()
        {
            for (const auto &name : outputs_)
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
        std::vector<std::string> outputs_;
        fs::path staging_;
    };

    /// A drawing script shipped beside the binary, the extension of the files it writes and what
    /// they show (for the warning when it fails).
    struct Drawer
    {
        const char *script;
        const char *extension;
        const char *what;
    };

    /// Runs each script (/usr/bin/python3 SCRIPT STAGING) on the output set. A script that fails
    /// is a warning on stderr, and its files are dropped: the rest is written.
    inline void drawOutputs(OutputSet &outputs, const std::string &program, std::initializer_list<Drawer> drawers)
    {
        for (const Drawer &d : drawers)
        {
            std::string script, why;
            try
            {
                script = shipped(d.script);
                why = runProgram({"/usr/bin/python3", script, outputs.staging().string()});
            }
            catch (const std::exception &e)
            {
                why = e.what();
            }
            if (!why.empty())
            {
                outputs.drop(d.extension);
                std::fprintf(stderr, "%s: warning: %s could not be drawn (/usr/bin/python3 %s: %s)\n", program.c_str(),
                             d.what, script.c_str(), why.c_str());
            }
        }
    }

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

    inline nlohmann::json vec(const flatlattice::Vec3 &v, unsigned int dim)
    {
        nlohmann::json a = nlohmann::json::array();
        for (unsigned int i = 0; i < dim; ++i)
            a.push_back(v[static_cast<int>(i)]);
        return a;
    }

    /// The yaw's figures of a trajectory in summary.json: `max_yaw_rate` (0: the yaw is held);
    /// where the scene plans the yaw `start_yaw`, `end_yaw` and `yaw_effort`; with the heading
    /// constraint `max_heading_error_deg`, the largest angle between the heading and the
    /// horizontal velocity where the constraint holds, every millisecond (the planner's check is
    /// certified).
    inline void addYawSummary(nlohmann::json &summary, const flatlattice::Scene &scene,
                              const flatlattice::Trajectory &t)
    {
        summary["max_yaw_rate"] = t.maxYawRate();
        if (scene.planYaw)
        {
            summary["start_yaw"] = t.start().yaw;
            summary["end_yaw"] = t.end().yaw;
            summary["yaw_effort"] = t.yawEffort();
        }
        if (std::isfinite(scene.fovHalfAngle))
        {
            double worst = 0.0;
            for (const flatlattice::TrajectorySample &s : t.sample(1e-3))
            {
                const flatlattice::Vec3 &v = s.state.v();
                if (std::hypot(v.x(), v.y()) <= scene.fovMinSpeed)
                    continue;
                worst = std::max(worst, flatlattice::headingAngle(s.state.yaw, v));
            }
            summary["max_heading_error_deg"] = worst * 180.0 / M_PI;
        }
    }

    /// The boxes, cylinders and spheres among the scene's obstacle entries of these indices.
    inline nlohmann::json shapesForPlots(const flatlattice::Scene &scene, const std::vector<std::size_t> &indices)
    {
        nlohmann::json shapes = nlohmann::json::array();
        for (const std::size_t i : indices)
        {
            const auto &o = scene.obstacleEntries[i];
            if (o.kind == "box" || o.kind == "cylinder" || o.kind == "sphere")
                shapes.push_back({{"kind", o.kind}, {"center", vec(o.center, 3)}, {"size", vec(o.size, 3)}});
        }
        return shapes;
    }

    /// At most kMaxPlotPoints of the points, a uniform subsample.
    inline nlohmann::json pointsForPlots(const std::vector<flatlattice::Vec3> &cloud)
    {
        nlohmann::json points = nlohmann::json::array();
        const std::size_t stride = cloud.size() / kMaxPlotPoints + 1;
        for (std::size_t i = 0; i < cloud.size(); i += stride)
            points.push_back(vec(cloud[i], 3));
        return points;
    }

    /// The points drawn for a cloud and for an OctoMap's or occupancy map's cubes (by their
    /// centres): at most kMaxPlotPoints of them, a uniform subsample.
    inline nlohmann::json pointsForPlots(const std::vector<flatlattice::Vec3> &cloud,
                                         const std::vector<flatlattice::OccupiedCell> &cubes)
    {
        std::vector<flatlattice::Vec3> points = cloud;
        for (const auto &c : cubes)
            points.push_back(c.centre);
        return pointsForPlots(points);
    }

    /// At most kMaxPlotPoints of the triangles (three vertices each), a uniform subsample.
    inline nlohmann::json trianglesForPlots(const std::vector<flatlattice::Vec3> &vertices)
    {
        nlohmann::json triangles = nlohmann::json::array();
        const std::size_t nt = vertices.size() / 3;
        const std::size_t stride = nt / kMaxPlotPoints + 1;
        for (std::size_t t = 0; t < nt; t += stride)
            triangles.push_back({vec(vertices[3 * t], 3), vec(vertices[3 * t + 1], 3), vec(vertices[3 * t + 2], 3)});
        return triangles;
    }

    /// What the drawing scripts need: bounds, obstacles, body, start and goal, and the limits with
    /// the norm they bound ("inf": each axis, "2": the vector's length).
    inline nlohmann::json sceneForPlots(const flatlattice::Scene &scene)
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
        if (scene.planYaw)
        {
            // the planned yaw (rad): its rate limit, the start's, the goal's and its tolerance
            j["limits"]["yaw_rate_max"] = scene.yawRateMax;
            if (std::isfinite(scene.fovHalfAngle))
            {
                j["limits"]["fov_half_angle"] = scene.fovHalfAngle;
                j["limits"]["fov_min_speed"] = scene.fovMinSpeed;
            }
            j["start_yaw"] = scene.start.yaw;
            if (std::isfinite(scene.goalYawTolerance))
            {
                j["goal_yaw"] = scene.goalState.yaw;
                j["goal_yaw_tolerance"] = scene.goalYawTolerance;
            }
        }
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
        std::vector<std::size_t> shapes;
        for (std::size_t i = 0; i < scene.obstacleEntries.size(); ++i)
            shapes.push_back(i);
        j["shapes"] = shapesForPlots(scene, shapes);
        std::vector<flatlattice::OccupiedCell> cubes;
        for (const auto &o : scene.obstacleEntries)
            cubes.insert(cubes.end(), o.cells.begin(), o.cells.end());
        j["points"] = pointsForPlots(scene.cloudPoints, cubes);
        j["triangles"] = trianglesForPlots(scene.meshTriangles);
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

    /// The command line parsed by `options` and the positional arguments. @throws UsageError for
    /// what boost::program_options refuses
    inline boost::program_options::variables_map parseCommandLine(
        int argc, char **argv, const boost::program_options::options_description &options,
        const boost::program_options::positional_options_description &positional)
    {
        namespace po = boost::program_options;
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
        return vm;
    }

    /// Prints `what()` on stderr every two seconds while it lives: progress of long work only
    /// (a quick run, or bad input, prints nothing).
    class Ticker
    {
    public:
        Ticker(std::string program, std::function<std::string()> what)
          : program_(std::move(program)), what_(std::move(what)), thread_([this] { run(); })
        {
        }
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
                std::fprintf(stderr, "%s: %s\n", program_.c_str(), what_().c_str());
        }
        std::string program_;
        std::function<std::string()> what_;
        std::mutex mutex_;
        std::condition_variable wake_;
        bool done_ = false;
        std::thread thread_;  // last: starts once the rest is ready
    };

    inline std::string shortNumber(double v)
    {
        char text[32];
        std::snprintf(text, sizeof text, "%g", v);
        return text;
    }

    inline std::string seconds(double s)
    {
        char text[32];
        std::snprintf(text, sizeof text, "%.0f s", s);
        return text;
    }

    inline std::vector<std::pair<std::string, std::string>> parseSets(const std::vector<std::string> &sets)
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
}  // namespace flatlattice::command
