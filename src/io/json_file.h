// Reading JSON input files (gains, tuning reports) strictly and within
// bounds: a regular file of at most 64 MiB, nesting at most 64 deep, no key
// twice in one object, numbers within double range. Every failure is an
// InputError naming `flag` (the option or command that read it) and the path.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace armtune {

inline constexpr int kMaxJsonDepth = 64;

nlohmann::json ReadJsonFile(const std::filesystem::path& path, std::string_view flag);
// The same for text already in memory; `where` names it in messages.
nlohmann::json ParseJsonStrict(std::string_view text, std::string_view where);

// j.dump() shortened to at most `max` characters, for messages.
std::string ShowJson(const nlohmann::json& j, size_t max = 60);

}  // namespace armtune
