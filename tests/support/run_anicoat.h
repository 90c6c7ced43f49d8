// Runs the built anicoat executable with arguments and captures its exit status and output.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "support/temp_dir.h"

namespace anicoat::test {

struct CommandRun {
    int status;          // exit status, -1 when the process did not exit normally
    std::string output;  // stdout and stderr together
};

inline CommandRun runAnicoat(const std::string& args, const TempDir& dir) {
    const auto log = dir / "anicoat-output.txt";
    const std::string cmd = std::string(ANICOAT_BINARY_DIR) + "/app/anicoat " + args + " > " + log.string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

}  // namespace anicoat::test
