// The uncertainty of the real arm against its model (SPEC section 8), one
// description per problem file ([uncertainty]), shared by `compare`'s
// mismatch scenario and by robust tuning.
//
// Plant k of a stream: each mass and length of the nominal plant scaled by
// U(1 - t, 1 + t) (t = mass_tolerance, length_tolerance), plus a payload
// U(0, payload_max) kg at the end of the last link. A URDF arm: the mass and
// rotational inertia of each moving body (the links between one joint and
// the next) scaled together by U(1 - mass_tolerance, 1 + mass_tolerance),
// centres of mass kept, the payload a point mass at the tip link's origin;
// its geometry is taken as exact (length_tolerance does not apply). The controller keeps the
// nominal model B^. With friction, each joint's damping and Coulomb
// friction are scaled by U(1 - friction_tolerance, 1 + friction_tolerance). Draws come from the counter-based generator of
// common/random.h, so plant k is a pure function of (seed, stream, k):
// identical for whoever asks, in any order, on any thread. Arm::Perturbed
// (model/arm.h) draws it; Arm::PayloadMax resolves the payload bound.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/name_value.h"

namespace armtune {

// An identified arm's uncertainty (SPEC section 14, [uncertainty]
// identified): the physically consistent fit's log-Cholesky coordinates
// theta (10 per link, model/log_cholesky.h, then each joint's armature,
// damping and Coulomb friction) and their covariance Sigma, as its
// identification report states them. Plant k draws
//   theta_k = theta + confidence L z_k,  L L^T = Sigma,  z_k ~ N(0, 1),
// so every drawn arm is physically consistent; a drawn drive term below 0
// is 0. Read from the report by the problem loader (problem/problem_file.h).
struct IdentifiedDraws {
  std::string sha256;                    // of `text`
  std::string text;                      // the canonical JSON they were read from (embedded in reports)
  Eigen::VectorXd theta;
  Eigen::MatrixXd factor;                // L, lower triangular
};

struct UncertaintySpec {
  double mass_tolerance = 0.2;           // relative, in [0, 1)
  double length_tolerance = 0.2;         // relative, in [0, 1)
  std::optional<double> payload_max_kg;  // [kg], >= 0; unset = 0.2 x the mass the last joint moves
  // Relative, in [0, 1); unset = 0.3. Each joint's damping and Coulomb
  // friction x U(1 - t, 1 + t) (SPEC section 11); an arm without friction
  // draws no such factor, so its plants are those it drew before.
  std::optional<double> friction_tolerance;
  double friction_tol() const { return friction_tolerance.value_or(0.3); }
  // An identification report (SPEC section 14), relative to the problem
  // file: plants are drawn from its fit's distribution instead (the
  // tolerances and the payload above do not apply), theta ~ N(theta^,
  // confidence^2 Sigma); confidence unset = 2.
  std::optional<std::string> identified;
  std::optional<double> confidence;
  double confidence_k() const { return confidence.value_or(2.0); }
  // What `identified` holds, filled by the problem loader; null without it.
  std::shared_ptr<const IdentifiedDraws> draws;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(Field("mass_tolerance", &mass_tolerance));
    a->Visit(Field("length_tolerance", &length_tolerance));
    a->Visit(Field("payload_max", &payload_max_kg));
    a->Visit(Field("friction_tolerance", &friction_tolerance));
    a->Visit(Field("identified", &identified));
    a->Visit(Field("confidence", &confidence));
  }
  // The keys, and the draws by their text's hash.
  bool operator==(const UncertaintySpec& o) const {
    auto hash = [](const std::shared_ptr<const IdentifiedDraws>& d) { return d ? d->sha256 : std::string(); };
    return mass_tolerance == o.mass_tolerance && length_tolerance == o.length_tolerance &&
           payload_max_kg == o.payload_max_kg && friction_tolerance == o.friction_tolerance && identified == o.identified &&
           confidence == o.confidence && hash(draws) == hash(o.draws);
  }
  std::string Validate() const;
};

// Streams of plants. Validation and `compare`'s mismatch scenario draw from
// the same stream (so they agree for the same seed); training draws from its
// own, so the optimizer never meets a validation plant.
enum class PlantStream : std::uint64_t { kValidation = 0, kTraining = 0x747261696e696e67ULL };

// The coordinates of plant k of a stream under [uncertainty] identified:
// theta^ + confidence L z_k, z_k standard normal from the counter-based
// generator (a pure function of seed, stream, k); fixed-order loops and
// the portable logarithm and cosine, so the same on every CPU.
// Arm::Perturbed maps them to the drawn arm.
Eigen::VectorXd IdentifiedCoordinates(const IdentifiedDraws& d, double confidence, std::uint64_t seed, PlantStream stream,
                                      long k);


}  // namespace armtune
