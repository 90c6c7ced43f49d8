#include "anicoat/core/util/error.h"

#include <sstream>

namespace anicoat::detail {

void failCheck(const char* cond, const std::string& msg, const char* file, int line) {
    std::ostringstream out;
    out << "internal check failed: " << msg << " (" << cond << " at " << file << ":" << line << ")";
    throw InvariantError(out.str());
}

}  // namespace anicoat::detail
