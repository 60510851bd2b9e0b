#include "tune/versions.h"

#include <Eigen/Core>
#include <fmt/format.h>
#ifdef ARMTUNE_HAVE_CERES
#include <ceres/version.h>
#endif
#ifdef ARMTUNE_HAVE_NLOPT
#include <nlopt.hpp>
#endif

namespace armtune {

nlohmann::json LibraryVersions() {
  nlohmann::json j{{"armtune", ARMTUNE_VERSION}};
#ifdef ARMTUNE_HAVE_NLOPT
  int a = 0, b = 0, c = 0;
  nlopt::version(a, b, c);
  j["nlopt"] = fmt::format("{}.{}.{}", a, b, c);
#endif
#ifdef ARMTUNE_HAVE_CERES
  j["ceres"] = CERES_VERSION_STRING;
#endif
  j["eigen"] = fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
  j["fmt"] = FMT_VERSION;
#if defined(__clang__)
  j["compiler"] = fmt::format("clang {}.{}.{}", __clang_major__, __clang_minor__, __clang_patchlevel__);
#elif defined(__GNUC__)
  j["compiler"] = fmt::format("g++ {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__);
#else
  j["compiler"] = "unknown";
#endif
  return j;
}

}  // namespace armtune
