#include "anicoat/core/util/parse_number.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "anicoat/core/util/error.h"

namespace anicoat {

namespace {

// Leading spaces, trailing spaces, tabs and '\r' are tolerated; anything else is part of the
// number and must parse.
std::string trimmed(std::string_view t) {
    std::size_t b = 0, e = t.size();
    while (b < e && (t[b] == ' ' || t[b] == '\t')) ++b;
    while (e > b && (t[e - 1] == ' ' || t[e - 1] == '\t' || t[e - 1] == '\r')) --e;
    return std::string(t.substr(b, e - b));
}

std::string shown(std::string_view t) {
    std::string s(t.substr(0, 40));
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 32) c = '?';
    return t.size() > 40 ? s + "..." : s;
}

}  // namespace

double parseDoubleStrict(std::string_view text, const std::string& field) {
    const std::string s = trimmed(text);
    if (s.empty()) throw ValueError(field + ": a number is required (empty)");
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size()) throw ValueError(field + ": '" + shown(text) + "' is not a number");
    if (!std::isfinite(v) || (errno == ERANGE && std::abs(v) > 1.0))
        throw ValueError(field + ": '" + shown(text) + "' is not a finite number");
    return v;
}

long long parseIntegerStrict(std::string_view text, const std::string& field, long long lo, long long hi) {
    const std::string s = trimmed(text);
    if (s.empty()) throw ValueError(field + ": an integer is required (empty)");
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (end != s.c_str() + s.size()) throw ValueError(field + ": '" + shown(text) + "' is not an integer");
    if (errno == ERANGE || v < lo || v > hi)
        throw ValueError(field + ": " + shown(text) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) +
                         "]");
    return v;
}

}  // namespace anicoat
