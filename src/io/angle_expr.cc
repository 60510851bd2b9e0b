#include "io/angle_expr.h"

#include <charconv>
#include <cmath>
#include <numbers>

namespace armtune {
namespace {

class Parser {
 public:
  explicit Parser(std::string_view s) : s_(s) {}

  std::optional<double> Parse(std::string* error) {
    std::optional<double> v = Expr();
    Skip();
    if (v && pos_ != s_.size()) Fail("unexpected '" + std::string(1, s_[pos_]) + "'");
    if (!err_.empty()) {
      *error = err_;
      return std::nullopt;
    }
    if (!std::isfinite(*v)) {
      *error = "not a finite number";
      return std::nullopt;
    }
    return v;
  }

 private:
  void Skip() {
    while (pos_ < s_.size() && s_[pos_] == ' ') ++pos_;
  }
  bool Eat(char c) {
    Skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void Fail(const std::string& msg) {
    if (err_.empty()) err_ = msg;
  }
  std::optional<double> Expr() {
    std::optional<double> v = Term();
    while (v) {
      if (Eat('+')) {
        auto r = Term();
        if (!r) return r;
        *v += *r;
      } else if (Eat('-')) {
        auto r = Term();
        if (!r) return r;
        *v -= *r;
      } else {
        break;
      }
    }
    return v;
  }
  std::optional<double> Term() {
    std::optional<double> v = Factor();
    while (v) {
      if (Eat('*')) {
        auto r = Factor();
        if (!r) return r;
        *v *= *r;
      } else if (Eat('/')) {
        auto r = Factor();
        if (!r) return r;
        if (*r == 0) {
          Fail("division by zero");
          return std::nullopt;
        }
        *v /= *r;
      } else {
        break;
      }
    }
    return v;
  }
  std::optional<double> Factor() {
    if (++depth_ > 64) {
      Fail("expression nested too deeply");
      return std::nullopt;
    }
    struct Leave { int& d; ~Leave() { --d; } } leave{depth_};
    if (Eat('-')) {
      auto v = Factor();
      if (v) *v = -*v;
      return v;
    }
    if (Eat('+')) return Factor();
    if (Eat('(')) {
      auto v = Expr();
      if (v && !Eat(')')) {
        Fail("missing ')'");
        return std::nullopt;
      }
      return v;
    }
    Skip();
    if (s_.substr(pos_, 2) == "pi") {
      pos_ += 2;
      return std::numbers::pi;
    }
    double x = 0;
    const char* first = s_.data() + pos_;
    const auto [ptr, ec] = std::from_chars(first, s_.data() + s_.size(), x);
    if (ec != std::errc() || ptr == first) {
      Fail(pos_ < s_.size() ? "expected a number or 'pi' at '" + std::string(s_.substr(pos_)) + "'"
                            : "expected a number or 'pi' at the end");
      return std::nullopt;
    }
    pos_ += static_cast<size_t>(ptr - first);
    return x;
  }

  std::string_view s_;
  size_t pos_ = 0;
  int depth_ = 0;
  std::string err_;
};

}  // namespace

std::optional<double> ParseAngleExpr(std::string_view text, std::string* error) {
  if (text.empty()) {
    *error = "empty expression";
    return std::nullopt;
  }
  return Parser(text).Parse(error);
}

}  // namespace armtune
