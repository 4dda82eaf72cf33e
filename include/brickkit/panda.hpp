// Constants of the Franka Emika Panda that are not in the URDF: the home pose, the acceleration
// and jerk limits (Franka's control parameters, /work/shared/reference/panda.md) and the names
// the models use.
#pragma once

#include <array>

namespace brickkit::panda {

inline constexpr int kDof = 7;

// Home pose (rad): elbow up, hand pointing down, fingers along the base's y axis.
inline constexpr std::array<double, kDof> kHomeQ = {0, 0, 0, -1.57079, 0, 1.57079, -0.7853};
// Home finger position (m, each finger; the opening is twice this).
inline constexpr double kHomeFinger = 0.04;

// Joint acceleration (rad/s^2) and jerk (rad/s^3) limits, J1..J7.
inline constexpr std::array<double, kDof> kMaxAcceleration = {15, 7.5, 10, 12.5, 15, 20, 20};
inline constexpr std::array<double, kDof> kMaxJerk = {7500, 3750, 5000, 6250, 7500, 10000, 10000};

// Cartesian limits of the TCP (Panda): translation speed (m/s), and in cobot mode.
inline constexpr double kMaxTcpSpeed = 1.7;
inline constexpr double kCobotTcpSpeed = 0.25;

// Link names of the chain in models/panda/panda.urdf.
inline constexpr const char* kBaseLink = "panda_link0";
inline constexpr const char* kTcpLink = "panda_hand_tcp";

}  // namespace brickkit::panda
