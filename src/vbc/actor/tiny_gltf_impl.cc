// The one translation unit that compiles tinygltf (see tiny_gltf_vbc.h). stb stays file-local.
#define STB_IMAGE_STATIC
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define TINYGLTF_IMPLEMENTATION
#include "vbc/actor/tiny_gltf_vbc.h"
