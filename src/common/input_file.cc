#include "common/input_file.h"

#include <fstream>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "common/cluster.h"
#include "common/error.h"

namespace armtune {

InputFileMessages InputFileMessages::For(const std::string& where, std::uintmax_t limit) {
  return {fmt::format("{}: no such file", where), fmt::format("{}: not a regular file", where),
          fmt::format("{}: larger than {} bytes", where, limit), fmt::format("{}: cannot open file", where)};
}

std::string ReadInputFile(const std::filesystem::path& path, std::uintmax_t limit, const InputFileMessages& m) {
  return cluster::detail::OnRoot([&] {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) throw InputError(m.missing);
    if (!std::filesystem::is_regular_file(status)) throw InputError(m.not_regular);
    if (std::filesystem::file_size(path, ec) > limit) throw InputError(m.too_large);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(m.unreadable);
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(m.unreadable);
    return ss.str();
  });
}

std::string ReadInputThrough(const std::function<std::string()>& read) {
  return cluster::detail::OnRoot([&] { return read(); });
}

bool InputFileExists(const std::filesystem::path& path, std::string* why) {
  // "" it exists, "-" it does not, anything else the reason it cannot tell.
  const std::string answer = cluster::detail::OnRoot([&] {
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) return std::string();
    return ec ? ec.message() : std::string("-");
  });
  if (why) *why = answer == "-" ? std::string() : answer;
  return answer.empty();
}

}  // namespace armtune
