#include "flatlattice/Trajectory.h"

#include "Validate.h"
#include "flatlattice/FlatStateSpace.h"
#include "flatlattice/Flatness.h"

#include <ompl/control/spaces/RealVectorControlSpace.h>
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
        /// A duration is a whole number of propagation steps when it is within this relative
        /// tolerance of one.
        constexpr double kStepMultipleTolerance = 1e-9;

        bool nearlyEqual(const FlatState &a, const FlatState &b, unsigned int order)
        {
            for (unsigned int m = 0; m < order; ++m)
                for (int i = 0; i < 3; ++i)
                {
                    const double x = a.d[m][i], y = b.d[m][i];
                    if (std::abs(x - y) > Trajectory::kContinuityTolerance * (1.0 + std::max(std::abs(x), std::abs(y))))
                        return false;
                }
            return true;
        }
    }  // namespace

    Trajectory::Trajectory(unsigned int dim, unsigned int order, const FlatState &start)
      : dim_(detail::requireRange("dim", dim, 2, 3)), order_(detail::requireRange("order", order, 1, kMaxOrder))
    {
        for (unsigned int m = 0; m < order; ++m)
        {
            detail::requireFiniteVector("start derivative " + std::to_string(m), start.d[m]);
            start_.d[m] = start.d[m];
            if (dim == 2)
                start_.d[m].z() = 0.0;
        }
        startTimes_.push_back(0.0);
    }

    FlatState Trajectory::end() const
    {
        return primitives_.empty() ? start_ : primitives_.back().end();
    }

    void Trajectory::append(const Vec3 &u, double tau)
    {
        primitives_.emplace_back(end(), u, tau, order_, dim_);
        startTimes_.push_back(startTimes_.back() + tau);
    }

    void Trajectory::append(const Primitive &primitive)
    {
        if (primitive.order() != order_ || primitive.dim() != dim_)
            throw std::invalid_argument("flatlattice: cannot append a primitive of order " +
                                        std::to_string(primitive.order()) + " and dim " +
                                        std::to_string(primitive.dim()) + " to a trajectory of order " +
                                        std::to_string(order_) + " and dim " + std::to_string(dim_));
        if (!nearlyEqual(primitive.start(), end(), order_))
            throw std::invalid_argument("flatlattice: primitive " + std::to_string(primitives_.size()) +
                                        " does not start where the trajectory ends (not C^" +
                                        std::to_string(order_ - 1) + ")");
        primitives_.push_back(primitive);
        startTimes_.push_back(startTimes_.back() + primitive.duration());
    }

    double Trajectory::duration() const
    {
        return startTimes_.back();
    }

    FlatState Trajectory::evaluate(double t) const
    {
        if (primitives_.empty())
            return start_;
        if (std::isnan(t))
            detail::fail("t", "a number", t);
        t = std::min(std::max(t, 0.0), duration());
        // the last primitive whose start time is <= t
        auto it = std::upper_bound(startTimes_.begin(), startTimes_.end() - 1, t);
        std::size_t i = static_cast<std::size_t>(std::distance(startTimes_.begin(), it)) - 1;
        i = std::min(i, primitives_.size() - 1);
        const double local = std::min(t - startTimes_[i], primitives_[i].duration());
        return primitives_[i].evaluate(local);
    }

    double Trajectory::integralSquaredDerivative(unsigned int m) const
    {
        detail::requireRange("derivative order m", m, 1, kMaxOrder);
        double J = 0.0;
        for (const Primitive &p : primitives_)
            for (unsigned int axis = 0; axis < dim_; ++axis)
            {
                const Polynomial q = p.axisPolynomial(axis, m);
                J += (q * q).integrate(0.0, p.duration());
            }
        return J;
    }

    double Trajectory::controlEffort() const
    {
        double J = 0.0;
        for (const Primitive &p : primitives_)
            J += p.controlEffort();
        return J;
    }

    double Trajectory::cost(double rho) const
    {
        double c = 0.0;
        for (const Primitive &p : primitives_)
            c += p.cost(rho);
        return c;
    }

    double Trajectory::maxMagnitude(unsigned int m, LimitNorm norm) const
    {
        double best = 0.0;
        for (const Primitive &p : primitives_)
            best = std::max(best, p.maxMagnitude(m, norm));
        return best;
    }

    std::vector<TrajectorySample> Trajectory::sample(double dt) const
    {
        detail::requirePositive("dt", dt);
        const double T = duration();
        std::vector<TrajectorySample> out;
        const auto steps = static_cast<std::size_t>(std::floor(T / dt));
        out.reserve(steps + 2);
        for (std::size_t i = 0; i <= steps; ++i)
        {
            const double t = static_cast<double>(i) * dt;
            if (t < T || i == 0)
                out.push_back({t, evaluate(t)});
        }
        if (T > 0.0)
            out.push_back({T, evaluate(T)});
        return out;
    }

    ompl::geometric::PathGeometric Trajectory::toPathGeometric(const ompl::base::SpaceInformationPtr &si,
                                                               double dt) const
    {
        detail::requirePositive("dt", dt);
        const ompl::base::StateSpace *space = si->getStateSpace().get();
        if (flatDimensionOf(space) != dim_)
            throw std::invalid_argument("flatlattice: state space '" + space->getName() + "' does not hold " +
                                        std::to_string(dim_) + "-D flat states");
        ompl::geometric::PathGeometric path(si);
        ompl::base::State *state = si->allocState();
        auto add = [&](const FlatState &s)
        {
            writeFlatState(space, s, state);
            path.append(state);
        };
        add(start_);
        for (std::size_t i = 0; i < primitives_.size(); ++i)
        {
            const Primitive &p = primitives_[i];
            const auto steps = static_cast<std::size_t>(std::ceil(p.duration() / dt));
            for (std::size_t s = 1; s <= steps; ++s)
                add(p.evaluate(p.duration() * static_cast<double>(s) / static_cast<double>(steps)));
        }
        si->freeState(state);
        return path;
    }

    ompl::control::PathControl Trajectory::toPathControl(const ompl::control::SpaceInformationPtr &si) const
    {
        const ompl::base::StateSpace *space = si->getStateSpace().get();
        if (flatDimensionOf(space) != dim_)
            throw std::invalid_argument("flatlattice: state space '" + space->getName() + "' does not hold " +
                                        std::to_string(dim_) + "-D flat states");
        const auto *cspace = dynamic_cast<const ompl::control::RealVectorControlSpace *>(si->getControlSpace().get());
        if (cspace == nullptr || cspace->getDimension() != dim_)
            throw std::invalid_argument("flatlattice: control space '" + si->getControlSpace()->getName() +
                                        "' is not a RealVectorControlSpace of dimension " + std::to_string(dim_));
        const double step = si->getPropagationStepSize();
        ompl::control::PathControl path(si);
        ompl::base::State *state = si->allocState();
        ompl::control::Control *control = si->allocControl();
        writeFlatState(space, start_, state);
        path.append(state);
        for (std::size_t i = 0; i < primitives_.size(); ++i)
        {
            const Primitive &p = primitives_[i];
            const double steps = std::round(p.duration() / step);
            if (steps < 1.0 || std::abs(steps * step - p.duration()) > kStepMultipleTolerance * p.duration())
            {
                si->freeState(state);
                si->freeControl(control);
                std::ostringstream msg;
                msg.precision(17);
                msg << "flatlattice: primitive " << i << " lasts " << p.duration()
                    << " s, not a whole multiple of the propagation step size " << step << " s";
                throw std::invalid_argument(msg.str());
            }
            double *values = control->as<ompl::control::RealVectorControlSpace::ControlType>()->values;
            for (unsigned int a = 0; a < dim_; ++a)
                values[a] = p.input()[a];
            writeFlatState(space, p.end(), state);
            path.append(state, control, p.duration());
        }
        si->freeState(state);
        si->freeControl(control);
        return path;
    }

    void Trajectory::writeCsv(std::ostream &out, double dt, double yaw) const
    {
        constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;
        auto samples = sample(dt);
        // the end state, not the last primitive at its end: the input stops there
        samples.back().state = end();
        std::ostringstream s;
        s.precision(std::numeric_limits<double>::max_digits10);
        s << kCsvHeader << '\n';
        for (const auto &sm : samples)
        {
            const Attitude att = Flatness::attitude(sm.state.a(), sm.state.j(), yaw, 0.0);
            // below jerk control the jerk is not defined (the acceleration jumps at junctions)
            const Vec3 rates = order_ >= 3 ? att.bodyRates : Vec3::Zero();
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

    void Trajectory::writeJson(std::ostream &out) const
    {
        out << toJson();
    }

    std::string Trajectory::toJson() const
    {
        auto vec = [&](const Vec3 &v)
        {
            nlohmann::json a = nlohmann::json::array();
            for (unsigned int i = 0; i < dim_; ++i)
                a.push_back(v[i]);
            return a;
        };
        nlohmann::json prims = nlohmann::json::array();
        for (const Primitive &p : primitives_)
        {
            nlohmann::json start = nlohmann::json::array();
            for (unsigned int m = 0; m < order_; ++m)
                start.push_back(vec(p.start().d[m]));
            prims.push_back({{"start", start}, {"input", vec(p.input())}, {"duration", p.duration()}});
        }
        nlohmann::json start = nlohmann::json::array();
        for (unsigned int m = 0; m < order_; ++m)
            start.push_back(vec(start_.d[m]));
        nlohmann::json j = {{"format", kJsonFormat}, {"version", kJsonVersion}, {"dim", dim_},
                            {"order", order_},       {"start", start},          {"primitives", prims}};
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

    Trajectory Trajectory::fromJson(const std::string &text)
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
        onlyKeys(j, {"format", "version", "dim", "order", "start", "primitives"}, "the top level");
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
        Trajectory traj(dim, order, readState(member(j, "start", "the top level"), dim, order, "\"start\""));
        const auto &prims = member(j, "primitives", "the top level");
        if (!prims.is_array())
            formatError("\"primitives\" must be an array");
        for (std::size_t i = 0; i < prims.size(); ++i)
        {
            const std::string where = "primitive " + std::to_string(i);
            const auto &p = prims[i];
            if (!p.is_object())
                formatError(where + " must be an object");
            onlyKeys(p, {"start", "input", "duration"}, where);
            const FlatState start = readState(member(p, "start", where), dim, order, where + " start");
            const Vec3 u = readVector(member(p, "input", where), dim, where + " input");
            const double tau = readNumber(member(p, "duration", where), where + " duration");
            if (!(tau > 0.0))
                formatError(where + " duration must be > 0");
            try
            {
                traj.append(Primitive(start, u, tau, order, dim));
            }
            catch (const std::invalid_argument &e)
            {
                formatError(where + ": " + e.what());
            }
        }
        return traj;
    }

    Trajectory Trajectory::readJson(std::istream &in)
    {
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (in.bad())
            formatError("could not read the stream");
        return fromJson(text);
    }
}  // namespace flatlattice
