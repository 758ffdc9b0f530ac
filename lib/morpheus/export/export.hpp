// The trajectory export (docs/export.md): at the end of a run with `output.export: true`,
// <run dir>/flight.glb (a self-contained glTF 2.0 binary: the environment, the vehicle as a node
// hierarchy, node animations of the samples) and <run dir>/replay.json (its manifest: which mesh
// each node shows, which CSV columns drive which node).
//
// Frames: the nodes below the root are in W (z up, metres) and the vehicle's frames; the root
// node "W_to_gltf" alone turns z-up into glTF's y-up: (X, Y, Z)_gltf = (x, z, -y)_W, an exact
// integer matrix. The vehicle hangs below "flight_origin" (originGridPoint), so that float32
// keys hold p_W far below 1e-6 m at any distance up to 2^14 m (docs/export.md "Precision").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "morpheus/export/recorder.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

// What the run loop knows about the run that the manifest records.
struct ExportRunInfo {
  std::string status = "ok";              // summary.json's status
  bool partial = false;                   // summary.json's partial
  std::vector<std::string> csv_columns;   // trajectory.csv's columns; empty: no CSV written
};

// The body's translation is split between two animated nodes: "flight_origin" carries p_W rounded
// to the grid 2^-10 m (exact in float32 for |p| < 2^14 m), "body" the remainder (|.| <= 2^-11 m,
// so float32 rounds it by < 3e-11 m). Their sum is p_W at every key.
constexpr double kOriginGrid = 1024.0;  // 1/m
Eigen::Vector3d originGridPoint(const Eigen::Vector3d& p_W);

// The GLB file's bytes, and the manifest's text.
std::string flightGlb(const Scenario& s, const std::vector<ExportSample>& samples);
std::string replayManifest(const Scenario& s, const std::vector<ExportSample>& samples, const ExportRunInfo& info);

// Write DIR/flight.glb.partial and DIR/replay.json.partial (io/output.hpp protocol); commitExport
// renames them. Throws OutputError when they cannot be written.
inline constexpr const char* kFlightGlb = "flight.glb";
inline constexpr const char* kReplayJson = "replay.json";
void writeExportPartial(const Scenario& s, const FlightRecorder& rec, const ExportRunInfo& info, const std::string& dir);
void commitExport(const std::string& dir);

// Node names (shared by the writer, the manifest and the tests). Arm i is 1-based.
std::string armAlphaNode(int i);
std::string armBetaNode(int i);
std::string rotorNode(int i, bool upper);
std::string environmentNode(const std::string& object);

}  // namespace morpheus
