// The viewer's action scripts (`anicoat-view --script FILE`, docs/viewer.md): one UI action per
// line, replayed one per frame in a real window so that tests and demos drive the viewer exactly
// as the panel does. Blank lines and lines starting with '#' are ignored.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace anicoat {

enum class ScriptVerb {
    Open,        // open DIR                       load a coating folder (relative to the script)
    Drop,        // drop PATH                      as if PATH were dropped on the window
    Mesh,        // mesh sphere|car|FILE.gltf
    Mode,        // mode reference|isotropic|shift|parametric|weighting
    Compare,     // compare off|side MODE|diff MODE|relative MODE|wipe MODE  against a second mode
    Light,       // light X Y Z [INTENSITY]         point light position (scene units)
    Exposure,    // exposure EV                     PNG / display exposure in stops
    Edit,        // edit NAME=VALUE                 a model parameter (degrees, w per degree), lobe, symmetric
    Alignment,   // alignment DEG                   anisotropy alignment rotation
    Source,      // source own|model|INDEX          anisotropy source of the shift mode (INDEX: 1-based open coating)
    Camera,      // camera orbit DYAW DPITCH | zoom FACTOR | pan DX DY | fit
    Undo,        // undo                            undo the last model edit
    Reset,       // reset                           params back to those the coating opened with
    SaveParams,  // save-params FILE                write the model params (JSON)
    LoadParams,  // load-params FILE
    Wait,        // wait N                          render N frames
    Screenshot,  // screenshot FILE.png|FILE.exr    the 3D view, without the panel
    WindowShot,  // window-shot FILE.png            the window as displayed (panel included unless --no-panel)
    Quit,        // quit
    Redo,        // redo                            redo the last undone edit
    Fit,         // fit                             fit the model to the coating's anisotropic slice
    SaveScene,   // save-scene FILE.json            camera, light, mesh, mode, alignment, exposure (scene_file.h)
    Sleep,       // sleep SECONDS                   keep rendering frames for that long (input from outside)
    Layout,      // layout FILE.json                the window's rectangles (view, panel, status bar, plots)
    Probe,       // probe X Y FILE.json             the hover readout at window pixel (X, Y), as JSON
    Wipe,        // wipe FRACTION                   the wipe line's position, 0..1 of the view's width
    Antialias,   // antialias on|off                2 × 2 supersampling of the 3D view (the panel's checkbox)
    Marker,      // marker on|off                   the light's marker over the view (the panel's checkbox)
    Field,       // field KIND|off                  the alignment panel's pattern (alignment_field.h kinds)
    FieldSet,  // field-set NAME=VALUE            a pattern parameter: rotationDeg, angleDeg, widthMm, … (degrees, mm)
    FieldSave,  // field-save FILE.json            the panel's Save: the field as alignment.json
};

// The forms of `compare` and of `camera`, by their first word (view_script.cpp names them).
enum class CompareForm { Off, Side, Difference, Relative, Wipe };  // off, side, diff, relative, wipe
enum class CameraMove { Orbit, Zoom, Pan, Fit };                   // orbit, zoom, pan, fit
std::optional<CompareForm> findCompareForm(const std::string& word);
std::optional<CameraMove> findCameraMove(const std::string& word);

struct ScriptAction {
    ScriptVerb verb;
    std::vector<std::string> args;  // the words after the verb (Edit: name and value split at '=')
    std::vector<double> numbers;    // numeric arguments, already parsed and checked
    int line = 0;                   // 1-based line in the file, for messages
    std::string text;               // the line as written
};

// Parses a script; paths (open, mesh FILE, screenshot, save/load-params) are resolved against
// `baseDir` unless absolute. Throws FormatError naming the file, the line and what is wrong.
std::vector<ScriptAction> parseScript(const std::string& text, const std::filesystem::path& baseDir,
                                      const std::string& fileName = "<script>");
std::vector<ScriptAction> loadScript(const std::filesystem::path& path);  // IoError / FormatError

const char* scriptVerbName(ScriptVerb verb);

}  // namespace anicoat
