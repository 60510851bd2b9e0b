// A matrix in a report: a JSON list of its rows (covariances, trajectories).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace armtune {

inline nlohmann::json MatrixRowsJson(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (long r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (long c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace armtune
