// The message of the anicoat::Error a call throws ("" when it throws none), for tests that check
// what an error says rather than only that one is thrown.
#pragma once

#include <functional>
#include <string>

#include "anicoat/core/util/error.h"

namespace anicoat::test {

inline std::string errorMessageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace anicoat::test
