#pragma once
// Text from users' files as it may appear in a message. Every reader that quotes a cell, a
// header, a key or a value in an error uses printable(), so that nothing of a binary or hostile
// file reaches a terminal that it would act on.
#include <cstddef>
#include <string>
#include <string_view>

namespace grainlab {

/// Length of the valid UTF-8 sequence at s[i]; 0 if the bytes there are not UTF-8 (overlong
/// forms, UTF-16 surrogates and code points above U+10FFFF are not).
std::size_t utf8_length(std::string_view s, std::size_t i);

/// `s` with control characters (C0, DEL and C1) and bytes that are not UTF-8 escaped as \t,
/// \xNN or \u00NN; at most `max_bytes` bytes of it, then "…".
std::string printable(std::string_view s, std::size_t max_bytes);

}  // namespace grainlab
