// An OBJ file's faces checked before assimp reads it: assimp 5.2's OBJ reader indexes a face's
// normals by the previous faces' layout, so a file mixing `f 1//1 2//1 3//1` with `f 1 2 3` was
// read out of bounds (SIGSEGV found by tests/fuzz/fuzz_mesh.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace morpheus {

// "" when every `f` line of the OBJ text gives each corner as v, v/vt, v//vn or v/vt/vn in one
// layout for the whole file, with every index (1-based, or negative: relative to the end) naming
// a `v`, `vt` or `vn` line above it, and no word glued to a v or f statement; otherwise what is
// wrong and on which line.
std::string objFaceProblem(const std::vector<std::uint8_t>& bytes);

}  // namespace morpheus
