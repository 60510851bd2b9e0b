// SHA-256 of a byte string as lowercase hex (OpenSSL's libcrypto), used to
// tie every report to the exact problem file it ran.
#pragma once

#include <string>
#include <string_view>

namespace armtune {

std::string Sha256Hex(std::string_view bytes);

}  // namespace armtune
