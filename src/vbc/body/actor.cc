#include "vbc/body/actor.h"

#include "vbc/util/exception.h"

namespace vbc {

void FinalizeActor(const std::string& source, Actor* actor) {
  actor->skeleton.Validate();
  actor->mesh.Validate();
  if (actor->weights.num_vertices() != actor->mesh.num_vertices()) {
    throw InputError(source, "", fmt::format("{} skin-weight sets for {} vertices",
                                             actor->weights.num_vertices(),
                                             actor->mesh.num_vertices()));
  }
  actor->canonical_joints = MapCanonicalJoints(actor->skeleton, source, &actor->joint_convention);
  const std::vector<uint8_t> joint_parts = JointBodyParts(actor->skeleton, actor->canonical_joints);
  actor->vertex_parts = VertexBodyParts(actor->weights, joint_parts);
  actor->face_parts = FaceBodyParts(actor->mesh, actor->vertex_parts);
  const std::vector<Rigid3d> rest = RestWorldFromJoint(actor->skeleton);
  const int head = actor->canonical_joints[static_cast<int>(CanonicalJoint::kHead)];
  HeadAndFaceFacets(actor->mesh, actor->face_parts, rest[head].translation(), &actor->head_faces,
                    &actor->face_faces);
}

void PoseActorMesh(const Actor& actor, const Pose& pose, std::vector<Vec3f>* positions,
                   std::vector<Vec3f>* normals) {
  SkinMesh(actor.mesh.positions, actor.mesh.normals, actor.weights,
           SkinningTransforms(actor.skeleton, pose), positions, normals);
}

}  // namespace vbc
