// Error types of anicoat. Libraries throw these and never print or exit; executables catch
// them, print one line and return a non-zero status.
#pragma once

#include <stdexcept>
#include <string>

namespace anicoat {

// Base of every recoverable anicoat failure. The message names the file, port or parameter.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A file or folder could not be read or written.
class IoError : public Error {
public:
    using Error::Error;
};

// Data was read but is malformed or inconsistent.
class FormatError : public Error {
public:
    using Error::Error;
};

// The instrument or its transport failed.
class DeviceError : public Error {
public:
    using Error::Error;
};

// A model fit could not be set up or did not converge.
class FitError : public Error {
public:
    using Error::Error;
};

// An option or parameter is outside its valid range.
class ValueError : public Error {
public:
    using Error::Error;
};

// A broken invariant: a bug in anicoat, never a user error.
class InvariantError : public std::logic_error {
public:
    using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] void failCheck(const char* cond, const std::string& msg, const char* file, int line);
}  // namespace detail

}  // namespace anicoat

// Always-on invariant check (also in release builds).
#define ANICOAT_CHECK(cond, msg)                                                     \
    do {                                                                             \
        if (!(cond)) ::anicoat::detail::failCheck(#cond, (msg), __FILE__, __LINE__); \
    } while (0)
