// State and input conventions of the psi = 0 model (paper eqs. (7)-(11)).
//
//   X = [x, x', y, y', z, z', theta, theta', phi, phi']   (m, m/s, rad, rad/s)
//   U = [u1, u2, u3]                                     (N, N m, N m)
//
// theta is pitch (rotation about body y, tilts thrust towards +x), phi is roll (rotation about
// body x, a positive phi tilts thrust towards -y, see eq. (8)). z points up; gravity acts along -z.
#pragma once

#include <Eigen/Core>

namespace flatquad {

using State = Eigen::Matrix<double, 10, 1>;
using Input = Eigen::Vector3d;

/// Index of each component in State.
namespace state_index {
inline constexpr int kX = 0;
inline constexpr int kVx = 1;
inline constexpr int kY = 2;
inline constexpr int kVy = 3;
inline constexpr int kZ = 4;
inline constexpr int kVz = 5;
inline constexpr int kTheta = 6;
inline constexpr int kThetaDot = 7;
inline constexpr int kPhi = 8;
inline constexpr int kPhiDot = 9;
}  // namespace state_index

}  // namespace flatquad
