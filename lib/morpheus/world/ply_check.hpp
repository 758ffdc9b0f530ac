// A PLY file's structure checked before assimp reads it: assimp 5.2's PLY reader trusts the
// header (a face list indexing vertices that the file does not hold, a binary body shorter than
// its header says, read out of bounds: found by tests/fuzz/fuzz_mesh.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace morpheus {

// "" when the bytes are a PLY file (ascii, binary_little_endian or binary_big_endian 1.0) whose
// header is well-formed, that has a `vertex` element with scalar x, y and z, whose body holds
// every element the header declares, and whose face lists (vertex_indices / vertex_index) index
// only declared vertices; otherwise what is wrong, in words.
std::string plyStructureProblem(const std::vector<std::uint8_t>& bytes);

}  // namespace morpheus
