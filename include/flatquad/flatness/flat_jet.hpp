// FlatJet: the flat outputs F = (x, y, z) and their time derivatives at one instant.
#pragma once

#include <Eigen/Core>

namespace flatquad {

/// Column k holds d^k/dt^k of (x, y, z), k = 0..MaxDerivative, in m/s^k.
template <int MaxDerivative>
using FlatJetN = Eigen::Matrix<double, 3, MaxDerivative + 1>;

/// Position to snap: what the state and inputs of model (7)-(11) depend on.
using FlatJet = FlatJetN<4>;

/// Axis rows of a FlatJet.
namespace axis {
inline constexpr int kX = 0;
inline constexpr int kY = 1;
inline constexpr int kZ = 2;
}  // namespace axis

}  // namespace flatquad
