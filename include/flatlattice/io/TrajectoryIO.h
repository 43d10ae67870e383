/// @file TrajectoryIO.h
/// @brief A Trajectory's files: CSV samples with the attitude, and the exact primitives as JSON.
#pragma once

#include "flatlattice/core/Trajectory.h"

#include <iosfwd>
#include <string>

namespace flatlattice
{
    /// The header of writeTrajectoryCsv.
    constexpr const char *kTrajectoryCsvHeader =
        "t,px,py,pz,vx,vy,vz,ax,ay,az,jx,jy,jz,roll,pitch,yaw,thrust,wx,wy,wz,tilt_deg";

    /// CSV with header kTrajectoryCsvHeader: a row at the times of trajectory.sample(dt). Position
    /// and derivatives 1..3 (m, s); roll, pitch, yaw (rad, Z-X-Y Euler angles) and thrust
    /// (collective, m/s^2) from Flatness with the planned yaw plus `yaw`; body rates wx, wy, wz (rad/s,
    /// body frame, from the jerk and the planned yaw rate) and the tilt of the thrust from the vertical
    /// (degrees). The rows before T hold evaluate(t) (inside a primitive, its input included); the
    /// row at T holds end(), the state where the input stops, so derivatives of the order and above
    /// are zero there (a trajectory that comes to rest ends with zero body rates). Below jerk control
    /// (order 1 or 2) the jerk is not defined (the input, velocity or acceleration, jumps at the
    /// junctions): the jerk columns are those of evaluate (0) and the body rates are written as 0.
    /// @throws std::invalid_argument if dt <= 0
    void writeTrajectoryCsv(std::ostream &out, const Trajectory &trajectory, double dt, double yaw = 0.0);

    /// JSON with the exact primitives: {"format": "flatlattice-trajectory", "version": 1, "dim",
    /// "order", "start", "primitives": [{"start": [[p], [v], ...], "input": [u], "duration": tau},
    /// ...]}; where the yaw turns or is not 0, also "start_yaw" (rad) at the top level and
    /// "start_yaw" and "yaw_rate" (rad/s) in every primitive (absent: 0). Doubles are written so that
    /// they read back bit for bit.
    std::string trajectoryToJson(const Trajectory &trajectory);
    void writeTrajectoryJson(std::ostream &out, const Trajectory &trajectory);
    /// Reads trajectoryToJson's format. @throws std::runtime_error naming what is wrong (malformed
    /// JSON with its byte offset, a missing or unknown key, a wrong type, a value out of range, a
    /// primitive that does not start where the previous one ended)
    Trajectory trajectoryFromJson(const std::string &text);
    Trajectory readTrajectoryJson(std::istream &in);
}  // namespace flatlattice
