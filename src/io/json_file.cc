#include "io/json_file.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "common/error.h"

namespace armtune {

namespace {
constexpr std::uintmax_t kMaxJsonBytes = 64u << 20;

// Thrown from the parser callback; turned into an InputError with context.
struct JsonRule {
  std::string what;
};
}  // namespace

std::string ShowJson(const nlohmann::json& j, size_t max) {
  // Containers deeper than the limit never get here; dump() is safe.
  std::string s = j.dump();
  return s.size() > max ? s.substr(0, max) + "..." : s;
}

nlohmann::json ParseJsonStrict(std::string_view text, std::string_view where) {
  std::vector<std::set<std::string>> keys;  // the keys seen, per open object
  auto cb = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (depth > kMaxJsonDepth) throw JsonRule{fmt::format("nested deeper than {} levels", kMaxJsonDepth)};
    if (event == E::object_start) keys.emplace_back();
    if (event == E::object_end && !keys.empty()) keys.pop_back();
    if (event == E::key && !keys.empty()) {
      const std::string k = parsed.get<std::string>();
      if (!keys.back().insert(k).second)
        throw JsonRule{fmt::format("key \"{}\" appears twice in one object", k.substr(0, 60))};
    }
    if (event == E::value && parsed.is_number_float() && !std::isfinite(parsed.get<double>()))
      throw JsonRule{"a number is outside the range of a double"};
    return true;
  };
  try {
    return nlohmann::json::parse(text.begin(), text.end(), cb);
  } catch (const JsonRule& r) {
    throw InputError(fmt::format("{}: not valid input JSON ({})", where, r.what));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: not valid JSON ({})", where, e.what()));
  }
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path, std::string_view flag) {
  const std::string where = fmt::format("{} {}", flag, path.string().substr(0, 300));
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InputError(fmt::format("{}: no such file", where));
  if (!std::filesystem::is_regular_file(status)) throw InputError(fmt::format("{}: not a regular file", where));
  if (std::filesystem::file_size(path, ec) > kMaxJsonBytes)
    throw InputError(fmt::format("{}: larger than {} bytes", where, kMaxJsonBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open file", where));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseJsonStrict(ss.str(), where);
}

}  // namespace armtune
