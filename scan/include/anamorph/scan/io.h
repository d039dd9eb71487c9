#pragma once
// Scan import: PLY (ASCII/binary, points or meshes), PCD, OBJ, STL and plain
// text XYZ/CSV/TXT (x y z [nx ny nz] [intensity], separated by spaces, tabs,
// commas or semicolons; lines starting with '#' and a non-numeric header line
// are skipped). Every format is read by a bounds-checked reader (PLY and
// OBJ/STL by the mesh module, PCD ascii/binary/binary_compressed by
// src/pcd_reader.cpp): a lying count or a truncated body is an error naming
// the file, never a crash or an allocation the file cannot fill.
#include <filesystem>
#include <string>
#include <string_view>

#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

struct ImportOptions {
  // Length unit of the file: "mm", "cm", "m", "in", or "auto" (default). With
  // "auto" a cloud whose bounding box diagonal is below 10 is taken to be in
  // metres and scaled by 1000 (a warning is recorded in ImportSummary).
  std::string units = "auto";
  void Check() const;
};

struct ImportSummary {
  double scale_to_mm = 1.0;  // factor applied to the file's coordinates
  std::string warning;       // non-empty when the unit was guessed
};

// Throws anamorph::Error naming the file for: missing/unreadable file, unknown
// extension, malformed content (what and where), no points, NaN/Inf
// coordinates (with the first bad row).
PointCloud LoadScan(const std::filesystem::path& path, const ImportOptions& options = {},
                    ImportSummary* summary = nullptr);

// LoadScan's parsing of bytes already in memory, without unit scaling.
// `extension` picks the format (".ply", ".pcd", ".xyz", ...); `what` starts
// every message (e.g. "scan file 'a.pcd'"). The result is validated.
PointCloud ParseScan(std::string_view data, const std::string& extension, const std::string& what);

// Binary little-endian PLY with x y z [nx ny nz] [intensity], written atomically.
void SaveScan(const std::filesystem::path& path, const PointCloud& cloud);

// Throws anamorph::Error if any coordinate is NaN/Inf or the cloud is empty.
void ValidateCloud(const PointCloud& cloud, const std::string& what);

}  // namespace anamorph::scan
