// Small vector aliases used across armtune.
// Vec2 holds one value per joint of the built-in two-link arm (index 0 =
// joint 1 at the base); JVec one value per joint of any arm, up to
// kMaxJoints, stored inline (Eigen's fixed maximum size: no heap).
#pragma once

#include <Eigen/Core>

namespace armtune {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

inline constexpr int kMaxJoints = 7;
using JVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
using JMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;

}  // namespace armtune
