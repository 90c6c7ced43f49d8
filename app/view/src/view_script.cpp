#include "anicoat/view/view_script.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "anicoat/core/util/enum_names.h"
#include "anicoat/core/util/error.h"

namespace anicoat {
namespace {

constexpr auto kVerbs = enumNames<ScriptVerb>("action", {
                                                            {ScriptVerb::Open, "open"},
                                                            {ScriptVerb::Drop, "drop"},
                                                            {ScriptVerb::Mesh, "mesh"},
                                                            {ScriptVerb::Mode, "mode"},
                                                            {ScriptVerb::Compare, "compare"},
                                                            {ScriptVerb::Light, "light"},
                                                            {ScriptVerb::Exposure, "exposure"},
                                                            {ScriptVerb::Edit, "edit"},
                                                            {ScriptVerb::Alignment, "alignment"},
                                                            {ScriptVerb::Source, "source"},
                                                            {ScriptVerb::Camera, "camera"},
                                                            {ScriptVerb::Undo, "undo"},
                                                            {ScriptVerb::Reset, "reset"},
                                                            {ScriptVerb::SaveParams, "save-params"},
                                                            {ScriptVerb::LoadParams, "load-params"},
                                                            {ScriptVerb::Wait, "wait"},
                                                            {ScriptVerb::Screenshot, "screenshot"},
                                                            {ScriptVerb::WindowShot, "window-shot"},
                                                            {ScriptVerb::Quit, "quit"},
                                                            {ScriptVerb::Redo, "redo"},
                                                            {ScriptVerb::Fit, "fit"},
                                                            {ScriptVerb::SaveScene, "save-scene"},
                                                            {ScriptVerb::Sleep, "sleep"},
                                                            {ScriptVerb::Layout, "layout"},
                                                            {ScriptVerb::Probe, "probe"},
                                                            {ScriptVerb::Wipe, "wipe"},
                                                            {ScriptVerb::Antialias, "antialias"},
                                                            {ScriptVerb::Field, "field"},
                                                            {ScriptVerb::Marker, "marker"},
                                                            {ScriptVerb::FieldSet, "field-set"},
                                                            {ScriptVerb::FieldSave, "field-save"},
                                                        });
static_assert(kVerbs.unique());

constexpr auto kCompareForms = enumNames<CompareForm>("compare form", {{CompareForm::Off, "off"},
                                                                       {CompareForm::Side, "side"},
                                                                       {CompareForm::Difference, "diff"},
                                                                       {CompareForm::Relative, "relative"},
                                                                       {CompareForm::Wipe, "wipe"}});
static_assert(kCompareForms.unique());
constexpr auto kCameraMoves = enumNames<CameraMove>(
    "camera move",
    {{CameraMove::Orbit, "orbit"}, {CameraMove::Zoom, "zoom"}, {CameraMove::Pan, "pan"}, {CameraMove::Fit, "fit"}});
static_assert(kCameraMoves.unique());

bool parseNumber(const std::string& s, double& out) {
    const char* end = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(s.data(), end, out);
    return ec == std::errc() && ptr == end && std::isfinite(out);
}

std::string resolve(const std::string& p, const std::filesystem::path& baseDir) {
    const std::filesystem::path path(p);
    return (path.is_absolute() ? path : baseDir / path).lexically_normal().string();
}

}  // namespace

const char* scriptVerbName(ScriptVerb verb) { return kVerbs.name(verb).data(); }
std::optional<CompareForm> findCompareForm(const std::string& word) { return kCompareForms.find(word); }
std::optional<CameraMove> findCameraMove(const std::string& word) { return kCameraMoves.find(word); }

std::vector<ScriptAction> parseScript(const std::string& text, const std::filesystem::path& baseDir,
                                      const std::string& fileName) {
    std::vector<ScriptAction> actions;
    std::istringstream in(text);
    std::string lineText;
    int lineNo = 0;
    while (std::getline(in, lineText)) {
        ++lineNo;
        if (!lineText.empty() && lineText.back() == '\r') lineText.pop_back();
        std::istringstream words(lineText);
        std::vector<std::string> w;
        for (std::string s; words >> s;) w.push_back(s);
        if (w.empty() || w[0][0] == '#') continue;

        const auto fail = [&](const std::string& what) {
            throw FormatError(fileName + ":" + std::to_string(lineNo) + ": " + what + " (in '" + lineText + "')");
        };
        ScriptAction a{ScriptVerb::Quit, {}, {}, lineNo, lineText};
        if (const std::optional<ScriptVerb> verb = kVerbs.find(w[0])) a.verb = *verb;
        else fail("unknown action '" + w[0] + "', not one of " + kVerbs.list());
        const std::vector<std::string> args(w.begin() + 1, w.end());
        const auto wantArgs = [&](std::size_t lo, std::size_t hi) {
            if (args.size() < lo || args.size() > hi)
                fail(std::string("'") + w[0] + "' takes " +
                     (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
                     " argument(s), got " + std::to_string(args.size()));
        };
        const auto numbers = [&](std::size_t from) {
            for (std::size_t i = from; i < args.size(); ++i) {
                double v = 0.0;
                if (!parseNumber(args[i], v)) fail("'" + args[i] + "' is not a finite number");
                a.numbers.push_back(v);
            }
        };

        switch (a.verb) {
            case ScriptVerb::Open:
            case ScriptVerb::Drop:
            case ScriptVerb::Screenshot:
            case ScriptVerb::WindowShot:
            case ScriptVerb::SaveParams:
            case ScriptVerb::LoadParams:
            case ScriptVerb::SaveScene:
            case ScriptVerb::Layout:
            case ScriptVerb::FieldSave:
                wantArgs(1, 1);
                a.args = {resolve(args[0], baseDir)};
                if (a.verb == ScriptVerb::Screenshot) {
                    const auto ext = std::filesystem::path(args[0]).extension().string();
                    if (ext != ".png" && ext != ".exr") fail("screenshot file must end in .png or .exr");
                }
                if (a.verb == ScriptVerb::WindowShot && std::filesystem::path(args[0]).extension() != ".png")
                    fail("window-shot file must end in .png");
                if ((a.verb == ScriptVerb::SaveScene || a.verb == ScriptVerb::Layout ||
                     a.verb == ScriptVerb::FieldSave) &&
                    std::filesystem::path(args[0]).extension() != ".json")
                    fail(std::string(scriptVerbName(a.verb)) + " file must end in .json");
                break;
            case ScriptVerb::Mesh:
                wantArgs(1, 1);
                a.args = {args[0] == "sphere" || args[0] == "car" ? args[0] : resolve(args[0], baseDir)};
                break;
            case ScriptVerb::Mode:
            case ScriptVerb::Field:
                wantArgs(1, 1);
                a.args = args;
                break;
            case ScriptVerb::Antialias:
            case ScriptVerb::Marker:
                wantArgs(1, 1);
                if (args[0] != "on" && args[0] != "off") fail(std::string(scriptVerbName(a.verb)) + " takes on or off");
                a.args = args;
                break;
            case ScriptVerb::FieldSet: {
                wantArgs(1, 1);
                const auto eq = args[0].find('=');
                if (eq == std::string::npos || eq == 0 || eq + 1 == args[0].size()) fail("field-set takes NAME=VALUE");
                a.args = {args[0].substr(0, eq), args[0].substr(eq + 1)};
                double v = 0.0;
                if (!parseNumber(a.args[1], v)) fail("'" + a.args[1] + "' is not a finite number");
                a.numbers.push_back(v);
                break;
            }
            case ScriptVerb::Compare: {
                wantArgs(1, 2);
                a.args = args;
                const std::optional<CompareForm> form = kCompareForms.find(args[0]);
                if (!form) fail("compare takes off, side MODE, diff MODE, relative MODE or wipe MODE");
                if (*form == CompareForm::Off) {
                    if (args.size() != 1) fail("'compare off' takes no mode");
                } else if (args.size() != 2) {
                    fail("'compare " + args[0] + "' needs a mode");
                }
                break;
            }
            case ScriptVerb::Light:
                wantArgs(3, 4);
                numbers(0);
                if (a.numbers.size() == 4 && a.numbers[3] < 0.0) fail("light intensity must be >= 0");
                break;
            case ScriptVerb::Exposure:
            case ScriptVerb::Alignment:
                wantArgs(1, 1);
                numbers(0);
                break;
            case ScriptVerb::Wait:
                wantArgs(1, 1);
                numbers(0);
                if (a.numbers[0] < 0 || a.numbers[0] != std::floor(a.numbers[0]) || a.numbers[0] > 100000)
                    fail("wait takes a frame count 0..100000");
                break;
            case ScriptVerb::Edit: {
                wantArgs(1, 1);
                const auto eq = args[0].find('=');
                if (eq == std::string::npos || eq == 0 || eq + 1 == args[0].size()) fail("edit takes NAME=VALUE");
                a.args = {args[0].substr(0, eq), args[0].substr(eq + 1)};
                double v = 0.0;
                if (a.args[0] != "lobe" && a.args[0] != "symmetric") {
                    if (!parseNumber(a.args[1], v)) fail("'" + a.args[1] + "' is not a finite number");
                    a.numbers.push_back(v);
                }
                break;
            }
            case ScriptVerb::Source:
                wantArgs(1, 1);
                a.args = args;
                if (args[0] != "own" && args[0] != "model") {
                    numbers(0);
                    if (a.numbers[0] < 1 || a.numbers[0] != std::floor(a.numbers[0]))
                        fail("source takes own, model or a 1-based coating index");
                }
                break;
            case ScriptVerb::Camera: {
                if (args.empty()) fail("camera takes orbit DYAW DPITCH, zoom FACTOR, pan DX DY or fit");
                a.args = {args[0]};
                const std::optional<CameraMove> move = kCameraMoves.find(args[0]);
                if (!move) fail("camera takes orbit, zoom, pan or fit");
                switch (*move) {
                    case CameraMove::Orbit:
                    case CameraMove::Pan: wantArgs(3, 3); break;
                    case CameraMove::Zoom: wantArgs(2, 2); break;
                    case CameraMove::Fit: wantArgs(1, 1); break;
                }
                numbers(1);
                if (*move == CameraMove::Zoom && !(a.numbers[0] > 0.0)) fail("zoom factor must be > 0");
                break;
            }
            case ScriptVerb::Probe:
                wantArgs(3, 3);
                for (std::size_t i = 0; i < 2; ++i) {
                    double v = 0.0;
                    if (!parseNumber(args[i], v)) fail("'" + args[i] + "' is not a finite number");
                    a.numbers.push_back(v);
                }
                if (std::filesystem::path(args[2]).extension() != ".json") fail("probe file must end in .json");
                a.args = {resolve(args[2], baseDir)};
                break;
            case ScriptVerb::Wipe:
                wantArgs(1, 1);
                numbers(0);
                if (a.numbers[0] < 0.0 || a.numbers[0] > 1.0) fail("wipe takes a fraction 0..1 of the view's width");
                break;
            case ScriptVerb::Sleep:
                wantArgs(1, 1);
                numbers(0);
                if (a.numbers[0] < 0 || a.numbers[0] > 600) fail("sleep takes 0..600 seconds");
                break;
            case ScriptVerb::Undo:
            case ScriptVerb::Redo:
            case ScriptVerb::Fit:
            case ScriptVerb::Reset:
            case ScriptVerb::Quit: wantArgs(0, 0); break;
        }
        actions.push_back(std::move(a));
    }
    return actions;
}

std::vector<ScriptAction> loadScript(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw IoError("cannot read script " + path.string());
    std::ostringstream s;
    s << f.rdbuf();
    if (f.bad()) throw IoError("error reading script " + path.string());
    const auto base = std::filesystem::absolute(path).parent_path();
    return parseScript(s.str(), base, path.string());
}

}  // namespace anicoat
