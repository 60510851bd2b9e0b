#include "tune/versions.h"

#include <Eigen/Core>
#include <ceres/version.h>
#include <fmt/format.h>
#include <nlopt.hpp>

namespace armtune {

nlohmann::json LibraryVersions() {
  int a = 0, b = 0, c = 0;
  nlopt::version(a, b, c);
  return {{"armtune", ARMTUNE_VERSION},
          {"nlopt", fmt::format("{}.{}.{}", a, b, c)},
          {"ceres", CERES_VERSION_STRING},
          {"eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
          {"fmt", FMT_VERSION},
          {"compiler", fmt::format("g++ {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__)}};
}

}  // namespace armtune
