// Writing report files without ever leaving a half-written one behind: the
// content goes to "<path>.tmp-<pid>" first and is renamed over <path> only
// when complete. Parent directories are created as needed.
#pragma once

#include <filesystem>
#include <string_view>

namespace armtune {

// Throws std::runtime_error naming the path if the file cannot be written.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

}  // namespace armtune
