// Mesh loading under hostile input (lib/morpheus/world/mesh.cpp, mesh_guard.cpp): zero-area and
// repeated triangles removed at load and counted in summary.json, a mesh left with none refused;
// every file a mesh pulls in (OBJ mtllib, glTF buffer uri) checked like the mesh itself (a FIFO, a
// device or a file over the size limit refused, never opened); a glTF node hierarchy bounded in
// depth and required to be a tree (no stack overflow, no exponential import).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/world/mesh.hpp"
#include "morpheus/world/mesh_guard.hpp"

using namespace morpheus;
using namespace morpheus::test;
namespace fs = std::filesystem;

namespace {

const std::string kExe = MORPHEUS_SIM_EXE;

std::string write(const TempDir& dir, const std::string& name, const std::string& text) {
  const fs::path p = dir.path() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

// A glTF 2.0 document: one triangle (0,0,0), (1,0,0), (0,1,0) as mesh 0; `nodes` the node array;
// the buffer a data URI or `buffer_uri`.
// The one triangle's vertex positions, 3 x 3 little-endian floats.
std::string triangleBytes() {
  const std::vector<float> v = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

// A glTF document of one triangle under `nodes`; its buffer is `buffer_uri`, or a data URI when
// that is empty (glb() below replaces it with the binary chunk).
nlohmann::json gltfDoc(const nlohmann::json& nodes, const std::string& buffer_uri = "") {
  const std::string bytes = triangleBytes();
  nlohmann::json doc = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", nodes},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"mode", 4}}}}}}},
      {"buffers", {{{"byteLength", bytes.size()},
                    {"uri", buffer_uri.empty() ? "data:application/octet-stream;base64," + base64(bytes) : buffer_uri}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteLength", bytes.size()}}}},
      {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                      {"min", {0, 0, 0}}, {"max", {1, 1, 0}}}}}};
  return doc;
}

// A chain of `depth` nodes, each translated by +1 along x, the last holding mesh 0.
nlohmann::json nodeChain(int depth) {
  nlohmann::json nodes = nlohmann::json::array();
  for (int i = 0; i < depth; ++i) {
    nlohmann::json n = {{"translation", {1.0, 0.0, 0.0}}};
    if (i + 1 < depth) n["children"] = {i + 1};
    else n["mesh"] = 0;
    nodes.push_back(n);
  }
  return nodes;
}

void put32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}

// A GLB holding only a JSON chunk (buffers as data URIs).
// A GLB container of `doc` whose buffer 0 is its binary chunk (the triangle's bytes), as the
// glTF 2.0 specification has it: that buffer has no uri.
std::string glb(nlohmann::json doc) {
  doc["buffers"][0].erase("uri");
  std::string json = doc.dump();
  while (json.size() % 4) json += ' ';
  std::string bin = triangleBytes();
  while (bin.size() % 4) bin += '\0';
  std::string out = "glTF";
  put32(out, 2);
  put32(out, static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  put32(out, static_cast<std::uint32_t>(json.size()));
  put32(out, 0x4E4F534Au);  // "JSON"
  out += json;
  put32(out, static_cast<std::uint32_t>(bin.size()));
  put32(out, 0x004E4942u);  // "BIN\0"
  return out + bin;
}

std::string loadError(const std::string& file) {
  try {
    loadMesh(file, "scenario.yaml:3:7");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A scenario flying open loop for 0.1 s with `mesh` placed 13 m away.
std::string scenarioWithMesh(const TempDir& dir, const std::string& mesh) {
  return write(dir, "scene.yaml",
               "name: meshed\nduration: 0.1\ncontroller:\n  type: open_loop\n  schedule:\n"
               "    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}\n"
               "world:\n  meshes:\n    - {file: " + mesh + ", position: [13, 0, 0]}\n");
}

// `morpheus-sim validate` under `timeout 30`: a loader that hangs exits 124.
CliResult validate(const std::string& scenario, const TempDir& tmp) {
  return runCommand("timeout", {"30", kExe, "validate", scenario}, tmp);
}

const char* kSquareObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";

}  // namespace

TEST(MeshLoad, ZeroAreaAndRepeatedTrianglesAreRemovedAndCounted) {
  TempDir dir;
  // Two good triangles (a unit square), a repeat of the first (rotated start vertex), the first
  // reversed (the other side: kept), a collinear one, one with a repeated vertex, and a far
  // vertex used only by a degenerate triangle (dropped with it).
  const std::string obj = write(dir, "m.obj",
                                std::string(kSquareObj) + "v 2 0 0\nv 50 50 50\n"
                                                          "f 2 3 1\nf 3 2 1\nf 1 2 5\nf 1 1 3\nf 6 6 1\n");
  const TriangleMesh m = loadMesh(obj, "here");
  EXPECT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.degenerate_removed, 3u);
  EXPECT_EQ(m.duplicate_removed, 1u);
  ASSERT_EQ(m.vertices.size(), 4u);  // only the square's corners are still used
  for (const Eigen::Vector3d& v : m.vertices) EXPECT_LE(v.cwiseAbs().maxCoeff(), 1.0);
  double area = 0.0;
  for (const Eigen::Vector3i& t : m.triangles) {
    area += 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
  }
  EXPECT_NEAR(area, 1.5, 1e-12);  // the square and its first half seen from the other side
}

TEST(MeshLoad, AMeshOfOnlyZeroAreaTrianglesIsBadInputNamingTheFile) {
  TempDir dir;
  const std::string obj = write(dir, "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\nf 1 1 4\n");
  const std::string msg = loadError(obj);
  EXPECT_NE(msg.find("scenario.yaml:3:7"), std::string::npos) << msg;
  EXPECT_NE(msg.find(obj), std::string::npos) << msg;
  EXPECT_NE(msg.find("no triangle with a non-zero area (3 degenerate"), std::string::npos) << msg;
  // Through the command line, 13 m away (the run used to go on with clearance 1e-323).
  TempDir out;
  const CliResult r = runCommand(kExe, {scenarioWithMesh(dir, obj), "--out", (out.path() / "o").string(), "--quiet"}, out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "flat.obj")) << r.output;
  EXPECT_FALSE(fs::exists(out.path() / "o" / "summary.json"));
}

TEST(MeshLoad, SummaryCountsTheTrianglesRemovedPerMesh) {
  TempDir dir, out;
  write(dir, "m.obj", std::string(kSquareObj) + "f 1 2 3\nf 1 2 3\nf 1 1 2\n");
  const fs::path o = out.path() / "o";
  const CliResult r = runCommand(kExe, {scenarioWithMesh(dir, "m.obj"), "--out", o.string(), "--quiet"}, out);
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json s = nlohmann::json::parse(readFile(o / "summary.json"));
  const nlohmann::json& m = s.at("world").at("meshes").at(0);
  EXPECT_EQ(m.at("triangles").get<int>(), 2);
  EXPECT_EQ(m.at("duplicate_triangles_removed").get<int>(), 2);
  EXPECT_EQ(m.at("degenerate_triangles_removed").get<int>(), 1);
}

TEST(MeshLoad, AnObjWhoseMtllibIsAFifoIsRefusedWithoutHanging) {
  TempDir dir, tmp;
  ASSERT_EQ(::mkfifo((dir.path() / "pipe.mtl").c_str(), 0600), 0);
  write(dir, "m.obj", std::string("mtllib pipe.mtl\n") + kSquareObj);
  const CliResult r = validate(scenarioWithMesh(dir, "m.obj"), tmp);
  EXPECT_EQ(r.code, 2) << r.output;  // 124: the loader blocked opening the FIFO
  EXPECT_TRUE(contains(r.output, "pipe.mtl: not a regular file (a FIFO)")) << r.output;
  EXPECT_TRUE(contains(r.output, "m.obj")) << r.output;
  // A device (through a symlink) is refused the same way (never opened).
  fs::create_symlink("/dev/zero", dir.path() / "dev.mtl");
  write(dir, "z.obj", std::string("mtllib dev.mtl\n") + kSquareObj);
  const std::string dev = loadError((dir.path() / "z.obj").string());
  EXPECT_NE(dev.find("dev.mtl: not a regular file (a character device)"), std::string::npos) << dev;
  // A missing mtllib is not an error (assimp goes on without materials), as before.
  write(dir, "n.obj", std::string("mtllib missing.mtl\n") + kSquareObj);
  EXPECT_EQ(loadMesh((dir.path() / "n.obj").string(), "here").triangles.size(), 2u);
}

TEST(MeshLoad, AGltfWhoseBufferUriIsAFifoIsRefusedWithoutHanging) {
  TempDir dir, tmp;
  ASSERT_EQ(::mkfifo((dir.path() / "data.bin").c_str(), 0600), 0);
  write(dir, "m.gltf", gltfDoc(nodeChain(1), "data.bin").dump());
  const CliResult r = validate(scenarioWithMesh(dir, "m.gltf"), tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "data.bin: not a regular file (a FIFO)")) << r.output;
  // The mesh file itself as a FIFO: refused before it is opened.
  ASSERT_EQ(::mkfifo((dir.path() / "fifo.glb").c_str(), 0600), 0);
  EXPECT_NE(loadError((dir.path() / "fifo.glb").string()).find("not a regular file (a FIFO)"), std::string::npos);
}

TEST(MeshLoad, FilesOverTheSizeLimitAreRefused) {
  TempDir dir;
  // A sparse file just over the limit (no disk used), as the mesh and as an OBJ's mtllib.
  const fs::path big = dir.path() / "big.stl";
  std::ofstream(big).close();
  fs::resize_file(big, kMaxMeshFileBytes + 1);
  EXPECT_NE(loadError(big.string()).find("larger than the limit of 512 MiB"), std::string::npos) << loadError(big.string());
  const fs::path mtl = dir.path() / "big.mtl";
  std::ofstream(mtl).close();
  fs::resize_file(mtl, kMaxMeshFileBytes + 1);
  write(dir, "m.obj", std::string("mtllib big.mtl\n") + kSquareObj);
  EXPECT_NE(loadError((dir.path() / "m.obj").string()).find("big.mtl: larger than the limit"), std::string::npos);
}

TEST(MeshLoad, ADeepNodeChainIsRefusedNotAStackOverflow) {
  TempDir dir, tmp;
  // 20000 nodes deep: assimp's recursive node import used to overflow the stack (SIGSEGV, exit -1).
  write(dir, "deep.glb", glb(gltfDoc(nodeChain(20000))));
  const CliResult r = validate(scenarioWithMesh(dir, "deep.glb"), tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "deep.glb")) << r.output;
  EXPECT_TRUE(contains(r.output, "the node hierarchy is deeper than 256 levels")) << r.output;
}

TEST(MeshLoad, ANodeChainAtTheDepthLimitLoadsWithEveryTransformApplied) {
  TempDir dir;
  const TriangleMesh m = loadMesh(write(dir, "ok.glb", glb(gltfDoc(nodeChain(kMaxMeshNodeDepth)))), "here");
  ASSERT_EQ(m.triangles.size(), 1u);
  // Each of the 256 nodes translates by +1 along x (x stays x in the y-up to z-up conversion).
  double xmin = 1e9;
  for (const Eigen::Vector3d& v : m.vertices) xmin = std::min(xmin, v.x());
  EXPECT_EQ(xmin, static_cast<double>(kMaxMeshNodeDepth));
  EXPECT_NE(loadError(write(dir, "over.glb", glb(gltfDoc(nodeChain(kMaxMeshNodeDepth + 1))))).find("deeper than 256"),
            std::string::npos);
}

TEST(MeshLoad, AGltfNodeGraphThatIsNotATreeIsRefused) {
  TempDir dir;
  // Node 2 under both 0 and 1 (a diamond: assimp imports it once per path; chains of diamonds
  // grow exponentially), and a cycle 0 -> 1 -> 0.
  const nlohmann::json diamond = {{{"children", {1, 2}}}, {{"children", {2}}}, {{"mesh", 0}}};
  EXPECT_NE(loadError(write(dir, "diamond.gltf", gltfDoc(diamond).dump())).find("node 2 has two parents"), std::string::npos);
  const nlohmann::json cycle = {{{"children", {1}}, {"mesh", 0}}, {{"children", {0}}}};
  EXPECT_NE(loadError(write(dir, "cycle.gltf", gltfDoc(cycle).dump())).find("has a cycle"), std::string::npos);
  // JSON nested deeper than assimp's recursive parser should see.
  std::string deep = R"({"asset":{"version":"2.0"},"extras":)";
  for (int i = 0; i < 100000; ++i) deep += '[';
  for (int i = 0; i < 100000; ++i) deep += ']';
  EXPECT_NE(loadError(write(dir, "nested.gltf", deep + "}")).find("nests 100001 levels"), std::string::npos);
}

namespace {

// A binary PLY of the triangle (0,0,0) (1,0,0) (0,1,0): float x, y, z per vertex; the face a
// uchar count and int indices `face`. `vertex_element` names the vertex element; the body is cut
// to `keep` bytes when keep >= 0.
std::string binaryPly(bool big_endian, const std::vector<int>& face, const std::string& vertex_element = "vertex",
                      long keep = -1) {
  std::string out = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement " + vertex_element +
                    " 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
                    "property list uchar int vertex_indices\nend_header\n";
  const std::size_t body = out.size();
  auto put = [&](const void* p, int n) {
    const auto* c = static_cast<const char*>(p);
    for (int i = 0; i < n; ++i) out += c[big_endian ? n - 1 - i : i];
  };
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (float x : v) put(&x, 4);
  const auto n = static_cast<std::uint8_t>(face.size());
  put(&n, 1);
  for (int i : face) put(&i, 4);
  if (keep >= 0) out.resize(body + static_cast<std::size_t>(keep));
  return out;
}

}  // namespace

// assimp's PLY reader trusts the header: a face indexing vertices the file does not declare, or a
// body shorter than the header, was read out of bounds (SIGSEGV found by fuzz_mesh). The loader
// checks the structure first; well-formed files in every PLY encoding still load.
TEST(MeshLoad, APlyIsCheckedAgainstItsHeaderBeforeAssimpReadsIt) {
  TempDir dir;
  for (bool big : {false, true}) {
    const TriangleMesh m = loadMesh(write(dir, big ? "big.ply" : "little.ply", binaryPly(big, {0, 1, 2})), "here");
    ASSERT_EQ(m.triangles.size(), 1u) << big;
    EXPECT_EQ(m.vertices.size(), 3u);
  }
  const std::string ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                            "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(loadMesh(write(dir, "ascii.ply", ascii), "here").triangles.size(), 1u);
  const auto refused = [&](const std::string& name, const std::string& bytes) {
    return loadError(write(dir, name, bytes));
  };
  EXPECT_NE(refused("index.ply", binaryPly(false, {0, 1, 3})).find("a face indexes vertex 3 of the 3"), std::string::npos);
  EXPECT_NE(refused("negative.ply", binaryPly(true, {0, -1, 2})).find("a face indexes vertex -1"), std::string::npos);
  // A face of no corners (tests/fuzz/findings/mesh_ply_face_of_no_corners: assimp's triangulation
  // aborted), of one and of two.
  for (const std::vector<int>& corners : {std::vector<int>{}, std::vector<int>{0}, std::vector<int>{0, 1}}) {
    const std::string msg = refused("few.ply", binaryPly(false, corners));
    EXPECT_NE(msg.find("a face has " + std::to_string(corners.size()) + " vertices (a face has at least 3)"), std::string::npos) << msg;
  }
  EXPECT_NE(refused("short.ply", binaryPly(false, {0, 1, 2}, "vertex", 20)).find("its body ends inside element 'vertex'"),
            std::string::npos);
  EXPECT_NE(refused("noface.ply", binaryPly(false, {0, 1, 2}, "vertex", 37)).find("its body ends inside element 'face'"),
            std::string::npos);
  // The fuzzer's input: the vertex element misspelt, so the face indexes vertices that do not exist.
  EXPECT_NE(refused("typo.ply", binaryPly(false, {0, 1, 2}, "v]rtex")).find("it has no element 'vertex'"),
            std::string::npos);
  EXPECT_NE(refused("asciishort.ply", ascii.substr(0, ascii.size() - 4)).find("its body ends inside element 'face'"),
            std::string::npos);
  EXPECT_NE(refused("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n")
                .find("not a PLY type"),
            std::string::npos);
  // A NUL inside an ascii number ends assimp's line but not a tokenizer's (fuzz_mesh: assimp's
  // triangulation then aborted on the face counts it misread).
  std::string nul = ascii;
  nul[nul.find("1 0 0\n") + 3] = '\0';
  EXPECT_NE(refused("nul.ply", nul).find("its ascii body holds the byte 0x00"), std::string::npos);
  const std::string msg = refused("nohead.ply", "ply\nformat ascii 1.0\nelement vertex 1\n");
  EXPECT_NE(msg.find("not a well-formed PLY file: its header has no end_header line"), std::string::npos) << msg;
  EXPECT_NE(msg.find("scenario.yaml:3:7"), std::string::npos) << msg;
}

// assimp's OBJ reader read out of bounds on a file mixing face layouts (fuzz_mesh): the faces
// are checked first; one layout per file, every index naming a line above it.
TEST(MeshLoad, AnObjsFacesAreCheckedBeforeAssimpReadsThem) {
  TempDir dir;
  const std::string v = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\n";
  for (const char* f : {"f 1 2 3\nf 1 3 4\n", "f 1//1 2//1 3//1\n", "f 1/1 2/1 3/1\n", "f 1/1/1 2/1/1 3/1/1\n", "f -4 -3 -2\n"}) {
    EXPECT_GE(loadMesh(write(dir, "ok.obj", v + f), "here").triangles.size(), 1u) << f;
  }
  EXPECT_NE(loadError(write(dir, "mixed.obj", v + "f 1//1 2//1 3//1 2//1\nf 1 2 2\n")).find("line 8: the face corner '1' has another layout than the faces from line 7"),
            std::string::npos);
  EXPECT_NE(loadError(write(dir, "far.obj", v + "f 1 2 5\n")).find("indexes a v line that is not above it"), std::string::npos);
  EXPECT_NE(loadError(write(dir, "vn.obj", v + "f 1//2 2//1 3//1\n")).find("indexes a vn line"), std::string::npos);
  EXPECT_NE(loadError(write(dir, "zero.obj", v + "f 0 1 2\n")).find("is not v, v/vt, v//vn or v/vt/vn"), std::string::npos);
  EXPECT_NE(loadError(write(dir, "slashes.obj", v + "f 1/1/1/1 2 3\n")).find("is not v, v/vt"), std::string::npos);
  EXPECT_NE(loadError(write(dir, "glued.obj", "v\"mode\"\n" + v + "f 1 2 3\n")).find("line 1: 'v\"mode\"' is not an OBJ statement"),
            std::string::npos);
}

// tests/fuzz/findings/mesh_obj_malformed_mtl: a valid square whose material library holds bytes
// that made assimp 5.2's MTL reader write through a wild pointer (SIGSEGV). The library is checked
// like every referenced file but not parsed: the mesh loads without materials.
TEST(MeshLoad, AnObjsMaterialLibraryIsCheckedButNotParsed) {
  TempDir dir;
  const char tail[] = "ew\x0b\0\0\0mtl red\nKd 1 0 0\nmap_Kd aux.bin\n";
  const std::string junk_mtl = "n" + std::string(31, '\xa7') + std::string(tail, sizeof tail - 1);
  write(dir, "aux.mtl", junk_mtl);
  const TriangleMesh m = loadMesh(write(dir, "sq.obj", "mtllib aux.mtl\no sq\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n"), "here");
  EXPECT_EQ(m.triangles.size(), 1u);
  EXPECT_EQ(m.vertices.size(), 3u);
}

// Every line of an OBJ is a statement the loader reads, with the arguments it takes; anything
// else names its line (the fuzz finding's OBJ had `v 1 1//1 ...` and a control byte before `f`).
TEST(MeshLoad, AnObjIsCheckedAgainstAStrictGrammar) {
  TempDir dir;
  const std::string v = "v 0 0 0\nv 1 0 0\nv 1 1 0\n";
  const std::string fine = "# a comment\nmtllib none.mtl\no sq\ng part\ns off\nusemtl red\n" + v +
                           "v 0 1 0 1\nv 0 2 0 0.5 0.5 0.5\nvt 0 0\nvn 0 0 1\nvp 0.5\nf 1 2 3\nl 1 2\np 1\n";
  EXPECT_EQ(loadMesh(write(dir, "fine.obj", fine), "here").triangles.size(), 1u);
  const std::pair<std::string, std::string> bad[] = {
      {"v 0 0 0\nv 1 0 0\nv 1 1//1 2//1\nf 1 2 3\n", "line 3: '1//1' in a v statement is not a finite number"},
      {v + "\x02" "f 1 2 3\n", "line 4: a control character (byte 0x02)"},
      {v + "f 1 2 3\x7f\n", "line 4: a control character (byte 0x7f)"},
      {"v 0 0\n" + v + "f 1 2 3\n", "line 1: a v statement with 2 numbers (expected 3, 4 or 6"},
      {"v 0 0 0 1 1\n" + v + "f 2 3 4\n", "line 1: a v statement with 5 numbers"},
      {"v 0 0 nan\n" + v + "f 2 3 4\n", "line 1: 'nan' in a v statement is not a finite number"},
      {v + "vn 0 1\nf 1 2 3\n", "line 4: a vn statement with 2 numbers (expected 3)"},
      {v + "vt\nf 1 2 3\n", "line 4: a vt statement with 0 numbers (expected 1 to 3)"},
      {v + "f 1 2\n", "line 4: an f statement with 2 corners (at least 3)"},
      {v + "l 1\nf 1 2 3\n", "line 4: an l statement with 1 corners (at least 2)"},
      {v + "l 1//1 2//1\nf 1 2 3\n", "line 4: the l corner '1//1' is not v or v/vt"},
      {v + "p 4\nf 1 2 3\n", "line 4: the p corner '4' indexes a v line that is not above it"},
      {v + "curv 0 1 1 2\nf 1 2 3\n", "line 4: 'curv' is not an OBJ statement the loader reads"},
  };
  for (const auto& [text, expected] : bad) {
    const std::string error = loadError(write(dir, "bad.obj", text));
    EXPECT_NE(error.find(expected), std::string::npos) << error << "\nexpected: " << expected;
  }
}

TEST(MeshLoad, OnlyTheDocumentedFormatsAreRead) {
  TempDir dir;
  const std::string off = write(dir, "m.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(loadError(off).find("not a supported mesh format"), std::string::npos) << loadError(off);
  // An OBJ holding another format's text is not read as that format.
  const std::string disguised = write(dir, "x.obj", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(loadError(disguised), "");
}
