// Reading JSON input files (gains, tuning reports) strictly and within
// bounds: a regular file of at most kMaxJsonBytes (160 MiB: a report that
// embeds a 1 MiB problem and three 8 MiB files, each escaped at worst 6x), nesting at most 64 deep, no key
// twice in one object, numbers within double range. Every failure is an
// InputError naming `flag` (the option or command that read it) and the path.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace armtune {

inline constexpr int kMaxJsonDepth = 64;
inline constexpr std::uintmax_t kMaxJsonBytes = 160u << 20;

// The byte offset of the first byte that is not valid UTF-8, or npos.
size_t FirstInvalidUtf8(std::string_view text);

// j as JSON text (indent < 0: one line). Strings that are not valid UTF-8
// (a path given on the command line) have their bad bytes replaced by
// U+FFFD instead of failing the whole report.
std::string DumpJson(const nlohmann::json& j, int indent = -1);

nlohmann::json ReadJsonFile(const std::filesystem::path& path, std::string_view flag);
// The same for text already in memory; `where` names it in messages.
nlohmann::json ParseJsonStrict(std::string_view text, std::string_view where);

// j.dump() shortened to at most `max` characters, for messages.
std::string ShowJson(const nlohmann::json& j, size_t max = 60);

}  // namespace armtune
