// The shape parameters `vbc actor fit` adapts a template actor with (issue 23, item 3): one
// length scale per bone segment (left and right alike) and one girth scale per body region.
//
// Segments run between canonical joints (body_parts.h): spine = pelvis -> chest -> neck, neck =
// neck -> head, clavicle = chest -> shoulder, upper arm = shoulder -> elbow, forearm = elbow ->
// wrist, thigh = hip -> knee, shin = knee -> ankle; head, hand and foot are the terminal parts
// below the head, wrist and ankle joints. A length scale s multiplies the rest offsets of the
// joints of its segment (their directions, and every rest rotation, are kept) and stretches the
// skin along the bone; a terminal part is scaled by s about its joint in all directions. A girth
// scale g moves the skin of its region (torso = abdomen and chest, head = neck, arms = upper arms
// and forearms, legs = thighs and shins) away from the bone by g, radially; the hips' offsets from
// the pelvis follow the torso's girth. Each vertex moves by the skin-weighted blend of what its
// influence joints' segments ask, so parts stay joined. The mesh is then moved vertically so that
// its lowest point stays where the template's was (feet on y = 0). Scale 1 everywhere is the
// identity.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/body/actor.h"

namespace vbc {

enum class LengthGroup : int {
  kSpine, kNeck, kHead, kClavicle, kUpperArm, kForearm, kHand, kThigh, kShin, kFoot,
};
inline constexpr int kNumLengthGroups = 10;
enum class GirthGroup : int { kTorso, kHead, kArms, kLegs };
inline constexpr int kNumGirthGroups = 4;

const char* LengthGroupName(LengthGroup group);  // "spine", "upper_arm", ...
const char* GirthGroupName(GirthGroup group);    // "torso", "arms", ...

struct ActorShape {
  // Layout of the parameter vector: the length scales, then the girth scales.
  static constexpr int kNumParameters = kNumLengthGroups + kNumGirthGroups;
  std::array<double, kNumParameters> scales;

  ActorShape() { scales.fill(1.0); }
  double& length(LengthGroup g) { return scales[static_cast<int>(g)]; }
  double length(LengthGroup g) const { return scales[static_cast<int>(g)]; }
  double& girth(GirthGroup g) { return scales[kNumLengthGroups + static_cast<int>(g)]; }
  double girth(GirthGroup g) const { return scales[kNumLengthGroups + static_cast<int>(g)]; }

  // "length.upper_arm", "girth.arms", ...
  static std::string ParameterName(int index);
  // {"length": {"spine": 1.0, ...}, "girth": {"torso": 1.0, ...}}
  nlohmann::json ToJson() const;
};

// Applies shapes to one template quickly (the fit applies hundreds): the template's segments,
// rest joint positions and skin are read once.
class ActorShaper {
 public:
  // Throws InputError naming `source` when the template lacks canonical joints.
  ActorShaper(const Actor& actor, const std::string& source);

  const Actor& actor() const { return *actor_; }

  // The template's rest mesh (positions, normals) and skeleton (rest offsets) with `shape`
  // applied; every other field of `shaped` is the template's. Cheap: no FinalizeActor.
  void Apply(const ActorShape& shape, Actor* shaped) const;

  // Apply() plus what FinalizeActor derives (parts, head facets) and the shape in the metadata
  // ("actor_fit": {"template": name, "shape": ActorShape::ToJson()}).
  Actor Shaped(const ActorShape& shape) const;

 private:
  // Where a joint's skin goes: stretched along the bone from the joint to `end` (a canonical
  // joint below it), or scaled uniformly about `origin` (terminal parts and joints without a
  // canonical joint below them are scaled about their part's joint).
  struct JointSegment {
    int origin = 0;          // skeleton joint the displacement is measured from
    int end = -1;            // skeleton joint the bone runs to; -1 = uniform about `origin`
    int length_index = -1;   // parameter scaling the bone (or the uniform scale); -1 = none
    int girth_index = -1;    // parameter scaling the distance from the bone; -1 = none
  };

  const Actor* actor_;
  std::vector<Vec3d> rest_joints_;       // per skeleton joint, world, at rest
  std::vector<int> offset_index_;        // per joint: parameter scaling its rest offset, -1 = none
  std::vector<JointSegment> segments_;   // per joint
  double min_height_ = 0;                // the template's lowest vertex (y)
};

}  // namespace vbc
