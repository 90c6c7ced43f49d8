// Strict number parsing for text from files and command lines: the whole string must be the
// number ("0.5abc" is an error, not 0.5), trailing spaces and a '\r' (CRLF files) are allowed,
// and the error names the field.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace anicoat {

// A finite double. Throws ValueError "<field>: '<text>' is not a number".
double parseDoubleStrict(std::string_view text, const std::string& field);

// An integer in [lo, hi] (decimal, optional sign). Throws ValueError naming the field when the
// text is not an integer or lies outside the range (no wraparound: "3000000000" for an int
// field is reported as out of range).
long long parseIntegerStrict(std::string_view text, const std::string& field,
                             long long lo = std::numeric_limits<long long>::min(),
                             long long hi = std::numeric_limits<long long>::max());

}  // namespace anicoat
