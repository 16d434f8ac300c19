// A procedural outfit for the sample actor: T-shirt, jeans, shoes, hair and a face, painted into
// the UV texture of the rest-pose mesh.
//
// The virtual studio films a textured actor and the synthesis (Xu et al., SIGGRAPH 2011, §5)
// warps those pixels, so the texture must carry sharp detail that makes a misaligned warp
// visible: lettering, stripes, seams and stitching a few texels wide, and a fine denim twill.
//
// Method: every triangle is rasterized in UV space (plus a few texels of padding across seams so
// bilinear lookups never reach the black background); each texel gets the rest-pose 3D point and
// normal it covers. The material follows from that point relative to the joints: the nearest bone
// segment (distance scaled by a nominal limb radius) names the limb, heights and distances along
// the bones give the boundaries (hem, sleeve end, neckline, waist, shoe top, hairline). Prints on
// the chest and back are mapped by the 3D (x, y) of the texel, so they read undistorted from the
// front (chest) and from behind (back).
//
// Conventions: texture row r, column c has its centre at uv ((c + 0.5) / size, (r + 0.5) / size),
// v down (mesh.h). Rest pose as in geometry/types.h: metres, +Y up, facing +Z, left = +X. Joint
// names are cmu_mb (joint_names.h). Colours are BGR 8-bit.
#pragma once

#include <cstdint>
#include <map>
#include <opencv2/core/mat.hpp>
#include <string>

#include "vbc/body/mesh.h"
#include "vbc/geometry/types.h"

namespace vbc {

struct OutfitOptions {
  // Width and height of the square texture, texels; in [64, 16384].
  int texture_size = 2048;
  // Seed of every noise pattern; same seed, same texture.
  uint32_t seed = 7;
  // Printed across the chest, readable from the front; at most 12 characters, may be empty.
  std::string chest_text = "VBC";
  // Printed large on the back, readable from behind; at most 4 characters, may be empty.
  std::string back_text = "07";
  // Texels painted beyond the triangles' UV edges so bilinear lookups stay on the surface; [0, 8].
  int padding_texels = 2;

  // T-shirt hem height above the Hips joint, metres; in [-0.1, 0.2].
  double hem_above_hips_m = 0.01;
  // Sleeve end as a fraction of the upper arm from shoulder (LeftArm) to elbow; in [0.05, 1].
  double sleeve_fraction = 0.5;
  // Width of the trim stripes at the hem, the sleeve ends and the collar, metres; in [0.002, 0.05].
  double trim_width_m = 0.012;
  // Shoe top height above the ankle (LeftFoot) joint, metres; in [-0.05, 0.1].
  double shoe_top_above_ankle_m = 0.02;
  // Height of the white sole band above the ground, metres; in [0.005, 0.06].
  double sole_height_m = 0.025;
  // Period of the diagonal denim twill, metres; in [0.001, 0.02] (about 4 texels on the legs at
  // 2048; faded out where the texture cannot hold 3 texels per period).
  double twill_period_m = 0.0045;
  // Width of the stitching lines on the jeans, metres; in [0.0005, 0.01].
  double stitch_width_m = 0.0018;
  // Width of the chest print (emblem and lettering), metres; in [0.05, 0.4].
  double chest_print_width_m = 0.21;

  cv::Vec3b shirt_color{40, 35, 205};        // saturated red
  cv::Vec3b trim_color{240, 240, 240};       // white collar band, hem and sleeve stripes
  cv::Vec3b accent_color{110, 40, 20};       // navy pin stripes beside the trim
  cv::Vec3b print_color{40, 220, 255};       // yellow emblem ring, back number
  cv::Vec3b lettering_color{250, 250, 250};  // chest lettering
  cv::Vec3b jeans_color{130, 75, 35};        // denim blue
  cv::Vec3b stitch_color{60, 165, 225};      // golden jeans stitching
  cv::Vec3b belt_color{25, 45, 85};          // brown leather
  cv::Vec3b shoe_color{40, 36, 34};          // dark shoe upper
  cv::Vec3b sole_color{235, 235, 235};       // white soles and laces
  cv::Vec3b skin_color{150, 180, 225};       // light skin
  cv::Vec3b hair_color{30, 45, 75};          // dark brown hair and eyebrows

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// Paints a procedural outfit into the UV texture of the rest-pose mesh. `joint_heads_in_world`
// holds the cmu_mb joint heads of the rest pose (at least Hips, LowerBack, Spine, Spine1, Neck,
// Neck1, Head and Left/Right Shoulder, Arm, ForeArm, Hand, UpLeg, Leg, Foot, ToeBase). Returns BGR
// 8-bit, texture_size^2; texels no triangle (or padding) reaches are black. Deterministic for a
// given seed. Throws InputError when the mesh has no UVs or a joint is missing.
cv::Mat PaintSampleOutfit(const OutfitOptions& options, const Mesh& rest_mesh,
                          const std::map<std::string, Vec3d>& joint_heads_in_world);

}  // namespace vbc
