// The anicoat-view window: GLFW, an OpenGL core-profile context, the Dear ImGui panel, mouse
// camera and light control, drag and drop, and the replay of action scripts (view_script.h).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace anicoat {

struct ViewerOptions {
    std::vector<std::filesystem::path> coatings;  // opened in order; the last one is shown
    std::optional<std::filesystem::path> params;  // model params for the first coating
    std::optional<std::filesystem::path> script;  // replay, then quit at its end
    std::string mesh = "sphere";
    std::string mode;  // empty: the coating's default
    int width = 1280;
    int height = 800;
    bool hidePanel = false;     // --no-panel (screenshots never show it)
    bool persistRecent = true;  // keep the recent list in the user's config
    void validate() const;      // ValueError naming the option
};

// Runs the window until it is closed or the script quits. Returns the process exit status:
// 0, or 1 when the window cannot be created or a script action failed (each failure is printed
// on stderr and shown in the panel; the session goes on).
int runViewer(const ViewerOptions& options);

}  // namespace anicoat
