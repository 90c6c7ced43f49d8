// The on-disk coating format (docs/dataset-format.md): a folder with coating.json, OpenEXR
// half-float tiles and a CSV table for the anisotropic slice.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "anicoat/core/dataset/coating.h"

namespace anicoat {

inline constexpr int kDatasetFormatVersion = 1;
inline constexpr const char* kManifestName = "coating.json";
// The largest tile side a coating may declare (and at most kMaxImagePixels pixels in all).
inline constexpr int kMaxTileSidePx = 8192;

// One reason why a folder is not a valid coating.
enum class DatasetProblem {
    MissingManifest,
    BadManifest,
    UnknownVersion,
    BadGrid,
    UnsafePath,
    MissingFile,
    ExtraFile,
    BadImageSize,
    BadChannelCount,
    UnreadableFile,
    BadValue,
    GridMismatch,
};

struct DatasetIssue {
    DatasetProblem problem;
    std::filesystem::path file;
    std::string message;  // names the file and what is wrong
};

struct LoadOptions {
    bool loadFull = true;     // read the full reference set when present
    bool checkValues = true;  // scan every value for NaN, Inf and negatives
};

// Every problem found in the folder, in a stable order; empty when it is a valid coating.
std::vector<DatasetIssue> validateDataset(const std::filesystem::path& dir);

// Loads a coating; throws FormatError (or IoError) whose message is that of the first problem
// and says how many more were found.
Coating loadCoating(const std::filesystem::path& dir, const LoadOptions& options = {});

struct SaveOptions {
    // Called after each file is written into the temporary folder with the number written so
    // far; a test throws from here to simulate an interrupted save.
    std::function<void(std::size_t)> onFileWritten;
    // Called at each step of the swap into place, with the step's name: "exchange" (before the
    // atomic exchange), "exchanged" (after it, before the old version is removed); without
    // RENAME_EXCHANGE: "aside" (before moving the old version aside), "place" (before moving
    // the new one into place), "placed". A crash-safety test kills the process from here.
    std::function<void(const char* step)> onSwapStep;
    // Use the two-rename fallback even where RENAME_EXCHANGE works (to test the fallback).
    bool forceTwoRenames = false;
};

// Writes the coating atomically: into a temporary sibling folder ".NAME.saving-PID-RANDOM",
// every file fsynced, then exchanged with `dir` in one renameat2(RENAME_EXCHANGE) and the old
// version removed. A kill or power cut at any moment leaves the previous or the new coating at
// `dir`, never a partial one or none. Where the file system lacks RENAME_EXCHANGE, two renames
// are used and a kill between them leaves the previous version in ".NAME.old-PID-..."; the next
// save to `dir` moves it back first. Temporaries of dead processes are removed on the next save.
void saveCoating(const Coating& coating, const std::filesystem::path& dir, const SaveOptions& options = {});

// File names carry the angles in degrees: characteristic/th05.00_td15.00.exr,
// full/th05.00_td15.00_ph030.00.exr.
std::string characteristicFileName(double theta_h, double theta_d);
std::string fullFileName(double theta_h, double theta_d, double phi_h);

// A short human summary (grid, slices, sizes, BRDF range), as `anicoat info` prints it.
std::string describeCoating(const Coating& coating);

}  // namespace anicoat
