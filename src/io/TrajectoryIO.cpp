#include "flatlattice/io/TrajectoryIO.h"

#include "flatlattice/core/Flatness.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <istream>
#include <iterator>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace flatlattice
{
    namespace
    {
        constexpr const char *kJsonFormat = "flatlattice-trajectory";
        constexpr int kJsonVersion = 1;
    }  // namespace

    void writeTrajectoryCsv(std::ostream &out, const Trajectory &trajectory, double dt, double yaw)
    {
        constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;
        auto samples = trajectory.sample(dt);
        // the end state, not the last primitive at its end: the input stops there
        samples.back().state = trajectory.end();
        samples.back().yawRate = 0.0;
        std::ostringstream s;
        s.precision(std::numeric_limits<double>::max_digits10);
        s << kTrajectoryCsvHeader << '\n';
        for (const auto &sm : samples)
        {
            const Attitude att = Flatness::attitude(sm.state.a(), sm.state.j(), yaw + sm.state.yaw, sm.yawRate);
            // below jerk control the jerk is not defined (the acceleration jumps at junctions)
            const Vec3 rates = trajectory.order() >= 3 ? att.bodyRates : Vec3::Zero();
            s << sm.t;
            for (unsigned int m = 0; m < 4; ++m)
                for (int i = 0; i < 3; ++i)
                    s << ',' << sm.state.d[m][i];
            s << ',' << att.roll << ',' << att.pitch << ',' << att.yaw << ',' << att.thrust;
            s << ',' << rates.x() << ',' << rates.y() << ',' << rates.z() << ',' << att.tilt * kDegreesPerRadian
              << '\n';
        }
        out << s.str();
    }

    void writeTrajectoryJson(std::ostream &out, const Trajectory &trajectory)
    {
        out << trajectoryToJson(trajectory);
    }

    std::string trajectoryToJson(const Trajectory &trajectory)
    {
        const unsigned int dim = trajectory.dim(), order = trajectory.order();
        auto vec = [&](const Vec3 &v)
        {
            nlohmann::json a = nlohmann::json::array();
            for (unsigned int i = 0; i < dim; ++i)
                a.push_back(v[i]);
            return a;
        };
        // the yaw's keys only where it turns or is not 0 (a trajectory without them holds yaw 0)
        bool yaw = trajectory.start().yaw != 0.0;
        for (const Primitive &p : trajectory.primitives())
            yaw = yaw || p.yawRate() != 0.0 || p.start().yaw != 0.0;
        nlohmann::json prims = nlohmann::json::array();
        for (const Primitive &p : trajectory.primitives())
        {
            nlohmann::json start = nlohmann::json::array();
            for (unsigned int m = 0; m < order; ++m)
                start.push_back(vec(p.start().d[m]));
            prims.push_back({{"start", start}, {"input", vec(p.input())}, {"duration", p.duration()}});
            if (yaw)
            {
                prims.back()["start_yaw"] = p.start().yaw;
                prims.back()["yaw_rate"] = p.yawRate();
            }
        }
        nlohmann::json start = nlohmann::json::array();
        for (unsigned int m = 0; m < order; ++m)
            start.push_back(vec(trajectory.start().d[m]));
        nlohmann::json j = {{"format", kJsonFormat}, {"version", kJsonVersion}, {"dim", dim},
                            {"order", order},        {"start", start},          {"primitives", prims}};
        if (yaw)
            j["start_yaw"] = trajectory.start().yaw;
        return j.dump(1) + "\n";
    }

    namespace
    {
        [[noreturn]] void formatError(const std::string &what)
        {
            throw std::runtime_error("flatlattice: trajectory JSON: " + what);
        }

        const nlohmann::json &member(const nlohmann::json &obj, const char *key, const std::string &where)
        {
            auto it = obj.find(key);
            if (it == obj.end())
                formatError(where + " has no \"" + key + "\"");
            return *it;
        }

        void onlyKeys(const nlohmann::json &obj, std::initializer_list<const char *> keys, const std::string &where)
        {
            for (auto it = obj.begin(); it != obj.end(); ++it)
                if (std::none_of(keys.begin(), keys.end(), [&](const char *k) { return it.key() == k; }))
                    formatError(where + " has an unknown key \"" + it.key() + "\"");
        }

        unsigned int readUnsigned(const nlohmann::json &v, const std::string &where)
        {
            if (!v.is_number_integer())
                formatError(where + " must be an integer");
            return static_cast<unsigned int>(std::max<long long>(0, std::min<long long>(v.get<long long>(), 1000)));
        }

        double readNumber(const nlohmann::json &v, const std::string &where)
        {
            if (!v.is_number())
                formatError(where + " must be a number");
            const double x = v.get<double>();
            if (!std::isfinite(x))
                formatError(where + " must be finite");
            return x;
        }

        Vec3 readVector(const nlohmann::json &v, unsigned int dim, const std::string &where)
        {
            if (!v.is_array() || v.size() != dim)
                formatError(where + " must be an array of " + std::to_string(dim) + " numbers");
            Vec3 r = Vec3::Zero();
            for (unsigned int i = 0; i < dim; ++i)
                r[i] = readNumber(v[i], where + "[" + std::to_string(i) + "]");
            return r;
        }

        FlatState readState(const nlohmann::json &v, unsigned int dim, unsigned int order, const std::string &where)
        {
            if (!v.is_array() || v.size() != order)
                formatError(where + " must be an array of " + std::to_string(order) + " vectors (p, v, ...)");
            FlatState s;
            for (unsigned int m = 0; m < order; ++m)
                s.d[m] = readVector(v[m], dim, where + "[" + std::to_string(m) + "]");
            return s;
        }
    }  // namespace

    Trajectory trajectoryFromJson(const std::string &text)
    {
        nlohmann::json j;
        try
        {
            j = nlohmann::json::parse(text);
        }
        catch (const nlohmann::json::exception &e)  // parse errors and number overflow
        {
            formatError(std::string("malformed: ") + e.what());
        }
        if (!j.is_object())
            formatError("the top level must be an object");
        onlyKeys(j, {"format", "version", "dim", "order", "start", "start_yaw", "primitives"}, "the top level");
        const auto &format = member(j, "format", "the top level");
        if (!format.is_string() || format.get<std::string>() != kJsonFormat)
            formatError(std::string("\"format\" must be \"") + kJsonFormat + "\"");
        if (readUnsigned(member(j, "version", "the top level"), "\"version\"") != kJsonVersion)
            formatError("\"version\" must be " + std::to_string(kJsonVersion));
        const unsigned int dim = readUnsigned(member(j, "dim", "the top level"), "\"dim\"");
        const unsigned int order = readUnsigned(member(j, "order", "the top level"), "\"order\"");
        if (dim < 2 || dim > 3)
            formatError("\"dim\" must be 2 or 3");
        if (order < 1 || order > kMaxOrder)
            formatError("\"order\" must be in 1..4");
        FlatState first = readState(member(j, "start", "the top level"), dim, order, "\"start\"");
        if (j.contains("start_yaw"))
            first.yaw = readNumber(j["start_yaw"], "\"start_yaw\"");
        Trajectory traj(dim, order, first);
        const auto &prims = member(j, "primitives", "the top level");
        if (!prims.is_array())
            formatError("\"primitives\" must be an array");
        for (std::size_t i = 0; i < prims.size(); ++i)
        {
            const std::string where = "primitive " + std::to_string(i);
            const auto &p = prims[i];
            if (!p.is_object())
                formatError(where + " must be an object");
            onlyKeys(p, {"start", "input", "duration", "start_yaw", "yaw_rate"}, where);
            FlatState start = readState(member(p, "start", where), dim, order, where + " start");
            if (p.contains("start_yaw"))
                start.yaw = readNumber(p["start_yaw"], where + " start_yaw");
            const double yawRate = p.contains("yaw_rate") ? readNumber(p["yaw_rate"], where + " yaw_rate") : 0.0;
            const Vec3 u = readVector(member(p, "input", where), dim, where + " input");
            const double tau = readNumber(member(p, "duration", where), where + " duration");
            if (!(tau > 0.0))
                formatError(where + " duration must be > 0");
            try
            {
                traj.append(Primitive(start, u, tau, order, dim, yawRate));
            }
            catch (const std::invalid_argument &e)
            {
                formatError(where + ": " + e.what());
            }
        }
        return traj;
    }

    Trajectory readTrajectoryJson(std::istream &in)
    {
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (in.bad())
            formatError("could not read the stream");
        return trajectoryFromJson(text);
    }
}  // namespace flatlattice
