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

// One script line being parsed: its words, the action built from them, and the checks every
// action shares. Every failure names the file, the line and the line as written.
struct ScriptLine {
    const std::string& fileName;
    const std::filesystem::path& baseDir;
    std::string word;               // the action word as written
    std::vector<std::string> args;  // the words after it
    ScriptAction action;

    [[noreturn]] void fail(const std::string& what) const {
        throw FormatError(fileName + ":" + std::to_string(action.line) + ": " + what + " (in '" + action.text + "')");
    }
    void wantArgs(std::size_t lo, std::size_t hi) const {
        if (args.size() < lo || args.size() > hi)
            fail(std::string("'") + word + "' takes " +
                 (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
                 " argument(s), got " + std::to_string(args.size()));
    }
    double number(const std::string& s) const {
        double v = 0.0;
        if (!parseNumber(s, v)) fail("'" + s + "' is not a finite number");
        return v;
    }
    // Parses args[from..] as numbers into the action.
    void numbers(std::size_t from) {
        for (std::size_t i = from; i < args.size(); ++i) action.numbers.push_back(number(args[i]));
    }
    // Splits the one argument NAME=VALUE into the action's two args.
    void assignment(const std::string& usage) {
        wantArgs(1, 1);
        const auto eq = args[0].find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == args[0].size()) fail(usage);
        action.args = {args[0].substr(0, eq), args[0].substr(eq + 1)};
    }
};

// open, drop, screenshot, window-shot, save/load-params, save-scene, layout, field-save: one
// file, resolved against the script's folder, with the extension the action writes.
void parseFileAction(ScriptLine& l) {
    l.wantArgs(1, 1);
    const ScriptVerb verb = l.action.verb;
    l.action.args = {resolve(l.args[0], l.baseDir)};
    const std::filesystem::path file(l.args[0]);
    if (verb == ScriptVerb::Screenshot) {
        const auto ext = file.extension().string();
        if (ext != ".png" && ext != ".exr") l.fail("screenshot file must end in .png or .exr");
    }
    if (verb == ScriptVerb::WindowShot && file.extension() != ".png") l.fail("window-shot file must end in .png");
    if ((verb == ScriptVerb::SaveScene || verb == ScriptVerb::Layout || verb == ScriptVerb::FieldSave) &&
        file.extension() != ".json")
        l.fail(std::string(scriptVerbName(verb)) + " file must end in .json");
}

// mesh, mode, field, antialias, marker, source: one word.
void parseWordAction(ScriptLine& l) {
    l.wantArgs(1, 1);
    const std::string& arg = l.args[0];
    switch (l.action.verb) {
        case ScriptVerb::Mesh:
            l.action.args = {arg == "sphere" || arg == "car" ? arg : resolve(arg, l.baseDir)};
            return;
        case ScriptVerb::Antialias:
        case ScriptVerb::Marker:
            if (arg != "on" && arg != "off") l.fail(std::string(scriptVerbName(l.action.verb)) + " takes on or off");
            break;
        case ScriptVerb::Source:
            if (arg != "own" && arg != "model") {
                l.numbers(0);
                const double index = l.action.numbers[0];
                if (index < 1 || index != std::floor(index))
                    l.fail("source takes own, model or a 1-based coating index");
            }
            break;
        default: break;
    }
    l.action.args = l.args;
}

// field-set NAME=VALUE, edit NAME=VALUE (edit's lobe and symmetric take a word).
void parseAssignmentAction(ScriptLine& l) {
    if (l.action.verb == ScriptVerb::FieldSet) {
        l.assignment("field-set takes NAME=VALUE");
        l.action.numbers.push_back(l.number(l.action.args[1]));
        return;
    }
    l.assignment("edit takes NAME=VALUE");
    if (l.action.args[0] != "lobe" && l.action.args[0] != "symmetric")
        l.action.numbers.push_back(l.number(l.action.args[1]));
}

// light, exposure, alignment, wait, wipe, sleep: numbers in their ranges.
void parseNumberAction(ScriptLine& l) {
    const ScriptVerb verb = l.action.verb;
    l.wantArgs(verb == ScriptVerb::Light ? 3 : 1, verb == ScriptVerb::Light ? 4 : 1);
    l.numbers(0);
    const std::vector<double>& n = l.action.numbers;
    switch (verb) {
        case ScriptVerb::Light:
            if (n.size() == 4 && n[3] < 0.0) l.fail("light intensity must be >= 0");
            break;
        case ScriptVerb::Wait:
            if (n[0] < 0 || n[0] != std::floor(n[0]) || n[0] > 100000) l.fail("wait takes a frame count 0..100000");
            break;
        case ScriptVerb::Wipe:
            if (n[0] < 0.0 || n[0] > 1.0) l.fail("wipe takes a fraction 0..1 of the view's width");
            break;
        case ScriptVerb::Sleep:
            if (n[0] < 0 || n[0] > 600) l.fail("sleep takes 0..600 seconds");
            break;
        default: break;
    }
}

// compare off | compare side|diff|relative|wipe MODE.
void parseCompare(ScriptLine& l) {
    l.wantArgs(1, 2);
    l.action.args = l.args;
    const std::optional<CompareForm> form = kCompareForms.find(l.args[0]);
    if (!form) l.fail("compare takes off, side MODE, diff MODE, relative MODE or wipe MODE");
    if (*form == CompareForm::Off) {
        if (l.args.size() != 1) l.fail("'compare off' takes no mode");
    } else if (l.args.size() != 2) {
        l.fail("'compare " + l.args[0] + "' needs a mode");
    }
}

// camera orbit DYAW DPITCH | zoom FACTOR | pan DX DY | fit.
void parseCamera(ScriptLine& l) {
    if (l.args.empty()) l.fail("camera takes orbit DYAW DPITCH, zoom FACTOR, pan DX DY or fit");
    l.action.args = {l.args[0]};
    const std::optional<CameraMove> move = kCameraMoves.find(l.args[0]);
    if (!move) l.fail("camera takes orbit, zoom, pan or fit");
    switch (*move) {
        case CameraMove::Orbit:
        case CameraMove::Pan: l.wantArgs(3, 3); break;
        case CameraMove::Zoom: l.wantArgs(2, 2); break;
        case CameraMove::Fit: l.wantArgs(1, 1); break;
    }
    l.numbers(1);
    if (*move == CameraMove::Zoom && !(l.action.numbers[0] > 0.0)) l.fail("zoom factor must be > 0");
}

// probe X Y FILE.json.
void parseProbe(ScriptLine& l) {
    l.wantArgs(3, 3);
    for (std::size_t i = 0; i < 2; ++i) l.action.numbers.push_back(l.number(l.args[i]));
    if (std::filesystem::path(l.args[2]).extension() != ".json") l.fail("probe file must end in .json");
    l.action.args = {resolve(l.args[2], l.baseDir)};
}

// The arguments of one action, checked; the verb is already known.
void parseArguments(ScriptLine& l) {
    switch (l.action.verb) {
        case ScriptVerb::Open:
        case ScriptVerb::Drop:
        case ScriptVerb::Screenshot:
        case ScriptVerb::WindowShot:
        case ScriptVerb::SaveParams:
        case ScriptVerb::LoadParams:
        case ScriptVerb::SaveScene:
        case ScriptVerb::Layout:
        case ScriptVerb::FieldSave: parseFileAction(l); break;
        case ScriptVerb::Mesh:
        case ScriptVerb::Mode:
        case ScriptVerb::Field:
        case ScriptVerb::Antialias:
        case ScriptVerb::Marker:
        case ScriptVerb::Source: parseWordAction(l); break;
        case ScriptVerb::FieldSet:
        case ScriptVerb::Edit: parseAssignmentAction(l); break;
        case ScriptVerb::Light:
        case ScriptVerb::Exposure:
        case ScriptVerb::Alignment:
        case ScriptVerb::Wait:
        case ScriptVerb::Wipe:
        case ScriptVerb::Sleep: parseNumberAction(l); break;
        case ScriptVerb::Compare: parseCompare(l); break;
        case ScriptVerb::Camera: parseCamera(l); break;
        case ScriptVerb::Probe: parseProbe(l); break;
        case ScriptVerb::Undo:
        case ScriptVerb::Redo:
        case ScriptVerb::Fit:
        case ScriptVerb::Reset:
        case ScriptVerb::Quit: l.wantArgs(0, 0); break;
    }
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

        ScriptLine line{fileName,
                        baseDir,
                        w[0],
                        std::vector<std::string>(w.begin() + 1, w.end()),
                        {ScriptVerb::Quit, {}, {}, lineNo, lineText}};
        if (const std::optional<ScriptVerb> verb = kVerbs.find(w[0])) line.action.verb = *verb;
        else line.fail("unknown action '" + w[0] + "', not one of " + kVerbs.list());
        parseArguments(line);
        actions.push_back(std::move(line.action));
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
