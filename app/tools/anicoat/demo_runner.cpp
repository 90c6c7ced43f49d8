#include "demo_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "anicoat/core/util/error.h"

extern char** environ;

namespace anicoat::cli {

namespace fs = std::filesystem;

DemoRunner::DemoRunner(fs::path executable, fs::path logFile, std::size_t plannedSteps)
    : m_exe(std::move(executable)),
      m_log(std::move(logFile)),
      m_planned(plannedSteps),
      m_start(std::chrono::steady_clock::now()) {
    std::ofstream(m_log, std::ios::trunc) << "anicoat demo log\n";
}

std::string DemoRunner::commandLine(const std::vector<std::string>& args) {
    std::string s = "anicoat";
    for (const std::string& a : args) {
        const bool plain = a.find_first_of(" \t'\"$`\\*?;&|<>()") == std::string::npos && !a.empty();
        s += " ";
        s += plain ? a : "'" + a + "'";
    }
    return s;
}

void DemoRunner::note(const std::string& text) const { std::cout << "        " << text << std::endl; }

const StepRecord& DemoRunner::run(const std::string& label, const std::vector<std::string>& args) {
    const std::size_t index = m_steps.size() + 1;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
    std::string eta = "";
    if (index > 1 && m_planned >= index) {
        const double perStep = elapsed / double(index - 1);
        char buf[64];
        std::snprintf(buf, sizeof buf, "  (elapsed %.0f s, ETA %.0f s)", elapsed,
                      perStep * double(m_planned - index + 1));
        eta = buf;
    }
    std::cout << "[" << index << "/" << std::max(m_planned, index) << "] " << label << eta << std::endl;

    {
        std::ofstream log(m_log, std::ios::app);
        log << "\n$ " << commandLine(args) << "\n";
    }
    std::vector<std::string> storage;
    storage.push_back(m_exe.string());
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& s : storage) argv.push_back(s.data());
    argv.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, m_log.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    pid_t pid = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const int err = posix_spawn(&pid, m_exe.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (err != 0) throw IoError(m_exe.string() + ": cannot start the step '" + label + "'");
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {}
    StepRecord rec{label, args, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::string tail;
        std::ifstream in(m_log);
        std::string line, last;
        std::vector<std::string> lines;
        while (std::getline(in, line)) lines.push_back(line);
        for (std::size_t i = lines.size() > 6 ? lines.size() - 6 : 0; i < lines.size(); ++i)
            tail += "\n    " + lines[i];
        throw Error("demo step '" + label + "' failed (" + commandLine(args) + "); see " + m_log.string() + ":" + tail);
    }
    m_steps.push_back(rec);
    return m_steps.back();
}

}  // namespace anicoat::cli
