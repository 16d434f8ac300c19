#include "vbc/tracking/actor_shape.h"

#include <algorithm>

#include "vbc/util/exception.h"

namespace vbc {

namespace {

using C = CanonicalJoint;
using L = LengthGroup;
using G = GirthGroup;

int Index(L group) { return static_cast<int>(group); }
int Index(G group) { return kNumLengthGroups + static_cast<int>(group); }

bool IsShoulder(int c) { return c == static_cast<int>(C::kLeftShoulder) || c == static_cast<int>(C::kRightShoulder); }
bool IsHip(int c) { return c == static_cast<int>(C::kLeftHip) || c == static_cast<int>(C::kRightHip); }

// The length parameter of the bone that leaves canonical joint `a` (its main segment, or its
// terminal part).
int OutgoingLength(int a) {
  switch (static_cast<C>(a)) {
    case C::kPelvis: case C::kChest: return Index(L::kSpine);
    case C::kNeck: return Index(L::kNeck);
    case C::kHead: return Index(L::kHead);
    case C::kLeftShoulder: case C::kRightShoulder: return Index(L::kUpperArm);
    case C::kLeftElbow: case C::kRightElbow: return Index(L::kForearm);
    case C::kLeftWrist: case C::kRightWrist: return Index(L::kHand);
    case C::kLeftHip: case C::kRightHip: return Index(L::kThigh);
    case C::kLeftKnee: case C::kRightKnee: return Index(L::kShin);
    case C::kLeftAnkle: case C::kRightAnkle: return Index(L::kFoot);
  }
  return -1;
}

// The parameter scaling the bones between canonical joints `a` (above) and `b` (below; -1 = none
// below: `a`'s terminal part). The hips' offsets from the pelvis follow the torso's girth.
int SegmentLength(int a, int b) {
  if (a < 0) return -1;
  if (a == static_cast<int>(C::kChest) && IsShoulder(b)) return Index(L::kClavicle);
  if (a == static_cast<int>(C::kPelvis) && IsHip(b)) return Index(G::kTorso);
  return OutgoingLength(a);
}

bool IsTerminal(int a) {
  const int l = OutgoingLength(a);
  return l == Index(L::kHead) || l == Index(L::kHand) || l == Index(L::kFoot);
}

int PartGirth(BodyPart part) {
  using P = BodyPart;
  switch (part) {
    case P::kAbdomen: case P::kChest: return Index(G::kTorso);
    case P::kNeck: case P::kHead: return Index(G::kHead);
    case P::kLeftUpperArm: case P::kLeftForearm: case P::kRightUpperArm: case P::kRightForearm: return Index(G::kArms);
    case P::kLeftThigh: case P::kLeftShin: case P::kRightThigh: case P::kRightShin: return Index(G::kLegs);
    default: return -1;
  }
}

double ScaleAt(const ActorShape& shape, int index) { return index < 0 ? 1.0 : shape.scales[index]; }

}  // namespace

const char* LengthGroupName(LengthGroup group) {
  static const char* const kNames[kNumLengthGroups] = {"spine", "neck", "head", "clavicle", "upper_arm",
                                                       "forearm", "hand", "thigh", "shin", "foot"};
  return kNames[static_cast<int>(group)];
}

const char* GirthGroupName(GirthGroup group) {
  static const char* const kNames[kNumGirthGroups] = {"torso", "head", "arms", "legs"};
  return kNames[static_cast<int>(group)];
}

std::string ActorShape::ParameterName(int index) {
  VBC_CHECK(index >= 0 && index < kNumParameters);
  if (index < kNumLengthGroups) return std::string("length.") + LengthGroupName(static_cast<LengthGroup>(index));
  return std::string("girth.") + GirthGroupName(static_cast<GirthGroup>(index - kNumLengthGroups));
}

nlohmann::json ActorShape::ToJson() const {
  nlohmann::json length = nlohmann::json::object(), girth = nlohmann::json::object();
  for (int g = 0; g < kNumLengthGroups; ++g) length[LengthGroupName(static_cast<LengthGroup>(g))] = scales[g];
  for (int g = 0; g < kNumGirthGroups; ++g) girth[GirthGroupName(static_cast<GirthGroup>(g))] = scales[kNumLengthGroups + g];
  return {{"length", length}, {"girth", girth}};
}

ActorShaper::ActorShaper(const Actor& actor, const std::string& source) : actor_(&actor) {
  const Skeleton& skeleton = actor.skeleton;
  const int n = skeleton.num_joints();
  std::vector<std::string> missing;
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    const int j = actor.canonical_joints[c];
    if (j < 0 || j >= n) missing.push_back(CanonicalJointName(static_cast<CanonicalJoint>(c)));
  }
  if (!missing.empty())
    throw InputError(source, "", fmt::format("the skeleton lacks canonical joints ({}): a template must name all 16 "
                                             "(see vbc actor info)", fmt::join(missing, ", ")));
  if (actor.weights.num_vertices() != actor.mesh.num_vertices())
    throw InputError(source, "", fmt::format("{} skin-weight sets for {} vertices", actor.weights.num_vertices(), actor.mesh.num_vertices()));
  rest_joints_ = JointPositions(RestWorldFromJoint(skeleton));

  // Canonical joint of every joint, its nearest canonical ancestor (itself included), and the
  // first canonical joint below it (the lowest canonical index among the nearest ones).
  std::vector<int> canonical(n, -1), above(n, -1), below(n, -1);
  for (int c = 0; c < kNumCanonicalJoints; ++c) canonical[actor.canonical_joints[c]] = c;
  for (int j = 0; j < n; ++j) {
    const int p = skeleton.parents[j];
    above[j] = canonical[j] >= 0 ? canonical[j] : (p >= 0 ? above[p] : -1);
  }
  for (int j = n - 1; j > 0; --j) {
    const int p = skeleton.parents[j];
    const int c = canonical[j] >= 0 ? canonical[j] : below[j];
    if (c >= 0 && (below[p] < 0 || c < below[p])) below[p] = c;
  }

  // Rest offsets: the segment each joint's bone lies on.
  offset_index_.assign(n, -1);
  for (int j = 1; j < n; ++j) {
    const int b = canonical[j] >= 0 ? canonical[j] : below[j];
    offset_index_[j] = SegmentLength(above[skeleton.parents[j]], b);
  }

  // Skin: a joint with a canonical joint below it stretches along the bone to it; the others
  // follow their part's joint (uniformly in terminal parts, along the part's bone elsewhere).
  const std::vector<uint8_t> parts = JointBodyParts(skeleton, actor.canonical_joints);
  segments_.resize(n);
  for (int j = 0; j < n; ++j) {
    JointSegment& s = segments_[j];
    s.girth_index = PartGirth(static_cast<BodyPart>(parts[j]));
    const int a = above[j];
    if (a < 0) {  // above the pelvis
      s.origin = j;
      s.end = below[j] >= 0 ? actor.canonical_joints[below[j]] : -1;
      continue;
    }
    if (below[j] >= 0) {
      s.origin = j;
      s.end = actor.canonical_joints[below[j]];
      s.length_index = SegmentLength(a, below[j]);
    } else {
      const int a_joint = actor.canonical_joints[a];
      s.origin = a_joint;
      s.length_index = OutgoingLength(a);
      s.end = IsTerminal(a) || below[a_joint] < 0 ? -1 : actor.canonical_joints[below[a_joint]];
    }
  }
  min_height_ = actor.mesh.positions.empty() ? 0.0 : BoundingBox(actor.mesh.positions).min.y();
}

void ActorShaper::Apply(const ActorShape& shape, Actor* shaped) const {
  const Actor& actor = *actor_;
  shaped->skeleton = actor.skeleton;
  for (int j = 1; j < actor.skeleton.num_joints(); ++j)
    shaped->skeleton.rest_offsets[j] = ScaleAt(shape, offset_index_[j]) * actor.skeleton.rest_offsets[j];
  const std::vector<Vec3d> joints = JointPositions(RestWorldFromJoint(shaped->skeleton));
  // The up direction of the head (its girth is radial about it).
  const Vec3d head = rest_joints_[actor.canonical_joints[static_cast<int>(C::kHead)]];
  const Vec3d neck = rest_joints_[actor.canonical_joints[static_cast<int>(C::kNeck)]];
  const Vec3d head_up = (head - neck).norm() > 1e-9 ? Vec3d((head - neck).normalized()) : Vec3d::UnitY();

  const int num_vertices = actor.mesh.num_vertices();
  const bool has_normals = static_cast<int>(actor.mesh.normals.size()) == num_vertices;
  std::vector<Vec3f>& positions = shaped->mesh.positions;
  std::vector<Vec3f>& normals = shaped->mesh.normals;
  positions.resize(num_vertices);
  normals.resize(has_normals ? num_vertices : 0);
  for (int v = 0; v < num_vertices; ++v) {
    const Vec3d p = actor.mesh.positions[v].cast<double>();
    const Vec3d n = has_normals ? Vec3d(actor.mesh.normals[v].cast<double>()) : Vec3d::Zero();
    Vec3d moved = Vec3d::Zero(), normal = Vec3d::Zero();
    for (int i = 0; i < kMaxInfluences; ++i) {
      const double w = actor.weights.weights[v][i];
      if (w <= 0) continue;
      const JointSegment& s = segments_[actor.weights.joints[v][i]];
      const double length = ScaleAt(shape, s.length_index), girth = ScaleAt(shape, s.girth_index);
      const Vec3d o = rest_joints_[s.origin], offset = p - o;
      Vec3d target = joints[s.origin];
      // Per influence the skin's local map is diag(axial, girth, girth) about the bone's axis u;
      // normals take its inverse.
      Vec3d u = Vec3d::UnitY();
      double axial = length, radial_scale = girth;
      if (s.end >= 0 && (rest_joints_[s.end] - o).squaredNorm() > 1e-12) {
        const Vec3d bone = rest_joints_[s.end] - o;
        const double t = offset.dot(bone) / bone.squaredNorm();
        const Vec3d radial = offset - t * bone;
        const double t_in = std::clamp(t, 0.0, 1.0);
        target += t * bone + (length - 1) * t_in * bone + girth * radial;
        u = bone.normalized();
        if (t != t_in) axial = 1;
      } else {
        // Terminal part: uniform about its joint; the head's girth widens it about its up axis.
        u = head_up;
        const Vec3d along = offset.dot(u) * u;
        target += length * (along + girth * (offset - along));
        radial_scale = length * girth;
      }
      moved += w * target;
      if (has_normals) {
        const Vec3d n_along = n.dot(u) * u;
        normal += w * (n_along / axial + (n - n_along) / radial_scale);
      }
    }
    positions[v] = moved.cast<float>();
    if (has_normals) normals[v] = normal.norm() > 1e-12 ? Vec3f(normal.normalized().cast<float>()) : actor.mesh.normals[v];
  }

  // Feet stay on the floor: the lowest vertex where the template's was.
  const float shift = num_vertices > 0 ? static_cast<float>(min_height_ - BoundingBox(positions).min.y()) : 0.f;
  for (Vec3f& p : positions) p.y() += shift;
  shaped->skeleton.rest_offsets[0].y() += shift;
}

Actor ActorShaper::Shaped(const ActorShape& shape) const {
  Actor shaped = *actor_;
  Apply(shape, &shaped);
  FinalizeActor(actor_->name, &shaped);
  shaped.metadata["actor_fit"] = {{"template", actor_->name}, {"shape", shape.ToJson()}};
  return shaped;
}

}  // namespace vbc
