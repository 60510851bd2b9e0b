#include "io/json_file.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "common/input_file.h"
#include "common/error.h"

namespace armtune {

namespace {
// Thrown from the parser callback; turned into an InputError with context.
struct JsonRule {
  std::string what;
};
}  // namespace

size_t FirstInvalidUtf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    int len;
    std::uint32_t cp;
    if (c < 0x80) len = 1, cp = c;
    else if ((c & 0xE0) == 0xC0) len = 2, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0) len = 3, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0) len = 4, cp = c & 0x07;
    else return i;
    if (i + static_cast<size_t>(len) > s.size()) return i;
    for (int k = 1; k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + static_cast<size_t>(k)]);
      if ((d & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (d & 0x3F);
    }
    // Overlong forms, surrogates and code points beyond U+10FFFF are not UTF-8.
    static constexpr std::uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMin[len] || (cp >= 0xD800 && cp <= 0xDFFF) || cp > 0x10FFFF) return i;
    i += static_cast<size_t>(len);
  }
  return std::string_view::npos;
}

std::string DumpJson(const nlohmann::json& j, int indent) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string ShowJson(const nlohmann::json& j, size_t max) {
  // Containers deeper than the limit never get here; dump() is safe.
  std::string s = DumpJson(j);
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
  const std::string text = ReadInputFile(path, kMaxJsonBytes, InputFileMessages::For(where, kMaxJsonBytes));
  return ParseJsonStrict(text, where);
}

}  // namespace armtune
