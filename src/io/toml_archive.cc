#include "io/toml_archive.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include <fmt/format.h>

#include "common/error.h"
#include "io/angle_expr.h"

namespace armtune {
namespace toml_archive {
namespace {

// Edit distance, to suggest the key a misspelled one was meant to be.
size_t Distance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

bool IsBare(std::string_view k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

}  // namespace

void Fail(const Where& w, const toml::node* at, const toml::table& table, std::string_view key,
          std::string_view message) {
  const auto line = at ? at->source().begin.line : table.source().begin.line;
  throw InputError(fmt::format("{}:{}: {}{}: {}", w.file, line, w.section, key, message));
}

void FailValidation(const Where& w, const toml::table& table, const std::string& sentence) {
  // The sentence begins with the key, possibly dotted ("cost.ise") and
  // followed by an element index ("m[1] = ...").
  size_t end = 0;
  while (end < sentence.size() && sentence[end] != ' ' && sentence[end] != '[') ++end;
  const std::string key = sentence.substr(0, end);
  const toml::node* n = key.empty() ? nullptr : table.at_path(key).node();
  const auto line = n ? n->source().begin.line : table.source().begin.line;
  throw InputError(fmt::format("{}:{}: {}{}", w.file, line, w.section, sentence));
}

void RejectUnknownKeys(const Where& w, const toml::table& table, const std::set<std::string>& known) {
  for (auto&& [k, v] : table) {
    const std::string key(k.str());
    if (known.count(key)) continue;
    std::string hint;
    size_t best = 3;
    for (const auto& cand : known)
      if (size_t d = Distance(key, cand); d < best) best = d, hint = cand;
    Fail(w, &v, table, key, hint.empty() ? "unknown key" : fmt::format("unknown key (did you mean '{}'?)", hint));
  }
}

std::string Show(const toml::node& n) {
  std::ostringstream os;
  n.visit([&](auto&& v) { os << v; });
  std::string s = os.str();
  return s.size() > 40 ? s.substr(0, 40) + "..." : s;
}

std::optional<double> Number(const toml::node& n) {
  if (n.is_integer()) return static_cast<double>(n.as_integer()->get());
  if (n.is_floating_point()) return n.as_floating_point()->get();
  return std::nullopt;
}

std::optional<double> NumberOrAngle(const toml::node& n, bool angle, std::string* why) {
  if (auto v = Number(n)) return v;
  if (angle && n.is_string()) return ParseAngleExpr(n.as_string()->get(), why);
  return std::nullopt;
}

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);  // shortest representation that reads back exactly
}

std::string Quote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"') out += "\\\"";
    else if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (u < 0x20 || u == 0x7f) out += fmt::format("\\u{:04X}", u);
    else out += c;
  }
  return out + "\"";
}

std::string Key(std::string_view k) { return IsBare(k) ? std::string(k) : Quote(k); }

std::string ReadScalar(const toml::node& n, double* out, bool angle) {
  std::string why;
  const auto v = NumberOrAngle(n, angle, &why);
  if (!v || !std::isfinite(*v))
    return std::string("expected a finite number") + (angle ? " or an angle string such as \"pi/2\"" : "") +
           (why.empty() ? "" : " (" + why + ")");
  *out = *v;
  return {};
}

std::string ReadScalar(const toml::node& n, bool* out, bool) {
  if (!n.is_boolean()) return "expected true or false";
  *out = n.as_boolean()->get();
  return {};
}

std::string ReadScalar(const toml::node& n, std::string* out, bool) {
  if (!n.is_string()) return "expected a string";
  *out = n.as_string()->get();
  return {};
}

std::string ReadScalar(const toml::node& n, Limit* out, bool) {
  const char* expect = "expected an absolute limit (a number) or a ratio to the paper gains' value such as \"1.0x\"";
  if (const auto v = Number(n)) {
    if (!std::isfinite(*v)) return expect;
    *out = {*v, false};
    return {};
  }
  if (!n.is_string()) return expect;
  const std::string s = n.as_string()->get();
  if (s.size() < 2 || s.back() != 'x') return expect;
  char* end = nullptr;
  const double r = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() - 1 || !std::isfinite(r)) return expect;
  *out = {r, true};
  return {};
}

std::string ReadScalar(const toml::node& n, std::pair<double, double>* out, bool) {
  const toml::array* a = n.as_array();
  std::optional<double> lo, hi;
  if (a && a->size() == 2) lo = Number(*a->get(0)), hi = Number(*a->get(1));
  if (!lo || !hi || !std::isfinite(*lo) || !std::isfinite(*hi)) return "expected [lower, upper] (finite numbers)";
  *out = {*lo, *hi};
  return {};
}

std::string ReadWhole(const toml::node& n, double lo, double hi, double* out) {
  const auto v = Number(n);
  if (!v || !std::isfinite(*v) || *v != std::floor(*v) || *v < lo || *v > hi)
    return fmt::format("expected a whole number in [{}, {}]", FormatDouble(lo), FormatDouble(hi));
  *out = *v;
  return {};
}

}  // namespace toml_archive

toml::table ParseTomlText(std::string_view text, std::string_view file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}: TOML syntax error: {}", file, e.source().begin.line, e.description()));
  }
}

}  // namespace armtune
