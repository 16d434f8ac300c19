// Writing motions as BVH (e.g. a clip retargeted onto an actor, for any DCC tool to open).
//
// Each joint gets OFFSET = its rest offset and ZXY rotation channels holding
// rest_rotation * pose rotation, so rest rotations that BVH cannot express are baked in exactly;
// the root also has position channels. Leaf joints get an End Site from `Motion::end_sites` (or a
// short continuation of the parent bone when unknown).
#pragma once

#include <filesystem>
#include <string>

#include "vbc/motion/motion.h"

namespace vbc {

std::string MotionToBvh(const Motion& motion);
// Writes atomically.
void WriteBvh(const std::filesystem::path& path, const Motion& motion);

}  // namespace vbc
