// Debian's tinygltf (libtinygltf-dev, header-only), configured the same way in every translation
// unit that includes it (the macros change class members' defaults): the export writes glTF and
// loads nothing, so no image codecs and no external images.
#pragma once

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>
