// tinygltf under a private namespace.
//
// Debian's libdraco (pulled in by Assimp) exports its own build of tinygltf's symbols, and the
// dynamic linker may bind our calls to it (a different ABI: it crashes). vbc therefore compiles
// tinygltf itself (tiny_gltf_impl.cc) with the namespace renamed to vbc_tinygltf.
#pragma once

#define tinygltf vbc_tinygltf
#include <tiny_gltf.h>
