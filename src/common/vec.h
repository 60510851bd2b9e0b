// Small fixed-size vector aliases used across armtune.
// Vec2 holds one value per joint (index 0 = joint 1 at the base).
#pragma once

#include <Eigen/Core>

namespace armtune {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

}  // namespace armtune
