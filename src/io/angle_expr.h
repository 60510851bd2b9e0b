// Angle expressions for problem files: "pi/2", "-pi", "3*pi/4", "(1+1/3)*pi", "0.5".
// Grammar: expr = term {(+|-) term};  term = factor {(*|/) factor};
//          factor = (+|-) factor | number | "pi" | "(" expr ")".  Spaces allowed.
// Hand-written because it is a small recursive descent (angle_expr.cc); a general
// expression library would be a heavier dependency than the feature.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace armtune {

// The value in radians, or nullopt with *error set to what is wrong.
std::optional<double> ParseAngleExpr(std::string_view text, std::string* error);

}  // namespace armtune
