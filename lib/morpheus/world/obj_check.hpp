// An OBJ file checked against a strict grammar before assimp reads it. assimp 5.2's OBJ reader
// trusts its input: a file mixing `f 1//1 2//1 3//1` with `f 1 2 3` was read out of bounds, a word
// glued to `v` was counted differently (both SIGSEGV, found by tests/fuzz/fuzz_mesh.cpp). Only
// the geometry statements are accepted, each with the arguments it takes (docs/world.md "Meshes").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace morpheus {

// "" when the OBJ text is lines of: nothing, a `#` comment, `v x y z [w]` or `v x y z r g b`,
// `vt u [v [w]]`, `vn x y z`, `vp u [v [w]]` (finite numbers), `f` with 3 or more corners and
// `l` with 2 or more, each corner v, v/vt, v//vn or v/vt/vn in one layout for the whole file's
// faces, `p` with 1 or more v, every index (1-based, or negative: relative to the end) naming a
// `v`, `vt` or `vn` line above it; `o`, `g`, `s`, `usemtl`, `mtllib` with their names. Text only:
// no control character but tab and carriage return. Otherwise what is wrong and on which line.
std::string objProblem(const std::vector<std::uint8_t>& bytes);

}  // namespace morpheus
