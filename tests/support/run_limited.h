// Runs an executable as a child process with a wall-clock limit and measures what it cost:
// exit status, output, wall time and peak resident memory (wait4's ru_maxrss). The hostile-input
// tests use it to show that a bad file fails fast and small, not just that it fails.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace anicoat::test {

// The memory bound of a run on hostile input. Under AddressSanitizer freed memory stays resident
// in its quarantine (256 MB by default) and every allocation carries redzones, so the bound grows by
// the quarantine there; a decoder that believed a hostile header (14000 x 14000 RGB floats: 2.2 GB)
// is far beyond either.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr double kHostilePeakRssMb = 500.0 + 256.0;
#else
inline constexpr double kHostilePeakRssMb = 500.0;
#endif

struct LimitedRun {
    int status = -1;     // exit status; -signal when killed by a signal; -1000 on timeout
    std::string output;  // stdout and stderr together
    double wallS = 0.0;
    // The child's peak resident set size from wait4's ru_maxrss. An upper bound: Linux carries the
    // resident size of the forked copy of this (test) process over exec into the figure, so
    // it is at least this process's size when fork() ran.
    double peakRssMb = 0.0;
    bool timedOut = false;
};

// The non-empty lines of a run's output.
inline std::vector<std::string> outputLines(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    std::string l;
    while (std::getline(in, l))
        if (!l.empty()) lines.push_back(l);
    return lines;
}

inline LimitedRun runLimited(const std::vector<std::string>& args, const std::string& logFile, double limitS = 60.0) {
    LimitedRun r;
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid < 0) return r;
    if (pid == 0) {
        std::vector<char*> argv;
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        const int fd = ::open(logFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    int status = 0;
    rusage ru{};
    for (;;) {
        const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
        if (w == pid) break;
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > limitS) {
            ::kill(pid, SIGKILL);
            ::wait4(pid, &status, 0, &ru);
            r.timedOut = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    r.wallS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.peakRssMb = double(ru.ru_maxrss) / 1024.0;  // Linux reports kilobytes
    r.status = r.timedOut ? -1000 : (WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status));
    std::ifstream in(logFile);
    std::stringstream ss;
    ss << in.rdbuf();
    r.output = ss.str();
    return r;
}

}  // namespace anicoat::test
