// Runs the steps of `anicoat demo` as child anicoat processes, so that every figure of the
// report comes with the exact command that reproduces it. Prints progress with an ETA.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace anicoat::cli {

struct StepRecord {
    std::string label;
    std::vector<std::string> args;  // without the executable
    double seconds = 0.0;
};

class DemoRunner {
public:
    // `logFile` collects every child's stdout and stderr.
    DemoRunner(std::filesystem::path executable, std::filesystem::path logFile, std::size_t plannedSteps);

    // Runs `anicoat args...`; throws Error naming the step and the log when it fails.
    const StepRecord& run(const std::string& label, const std::vector<std::string>& args);

    // Shell form of a recorded command, as shown in the report ("anicoat render ...").
    static std::string commandLine(const std::vector<std::string>& args);

    const std::vector<StepRecord>& steps() const { return m_steps; }
    void addPlanned(std::size_t n) { m_planned += n; }
    // A progress line for work done in-process (no child).
    void note(const std::string& text) const;

private:
    std::filesystem::path m_exe;
    std::filesystem::path m_log;
    std::size_t m_planned;
    std::vector<StepRecord> m_steps;
    std::chrono::steady_clock::time_point m_start;
};

}  // namespace anicoat::cli
