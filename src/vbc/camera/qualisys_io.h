#pragma once

// Reader for Qualisys Track Manager (QTM) calibration exports (".qca.txt" XML), as shipped with the
// Pose2Sim demos. Conversion to vbc cameras (OpenCV pinhole + k1 k2 p1 p2 k3):
//   - <transform r11..r33 x y z>: x y z is the camera centre in the world in millimetres. The
//     matrix M = [r_ij] (row i, column j) has the camera axes as its ROWS, in a camera frame that
//     looks along -z with y up (OpenGL-like); so OpenCV cam_from_world rotation
//     R = diag(1, -1, -1) * M and t = -R * position / 1000 (metres). Verified on the Pose2Sim
//     demo (qualisys_io_test.cc): the four optical axes then converge (within ~0.3 m) on a point
//     in front of every camera near the image centres, and world +z (QTM's up) is up in every
//     portrait image. The "R = M^T" reading (M's columns as the camera axes), with either sign of
//     the axis, makes the axes diverge (least-squares "meeting point" behind or below cameras).
//   - <intrinsic>: focalLengthU/V and centerPointU/V are in 1/64-pixel sensor units;
//     fx = focalLengthU / 64, cx = centerPointU / 64 - fov_video.left (same for V/top).
//     radialDistortion1..3 -> k1 k2 k3 and tangentalDistortion1..2 -> p1 p2 taken as OpenCV
//     coefficients on normalized coordinates (Pose2Sim additionally divides them by 64, making
//     them negligible; the demo has no markers to decide which is right, and both are small).
//   - <fov_video left right top bottom>: image size = right - left + 1 by bottom - top + 1.
//   - viewrotation other than 0 (QTM rotates the displayed image) is rejected: supporting it
//     would need rotating images and intrinsics; the Pose2Sim data has 0 everywhere.
//   - The camera name is the 'serial' attribute (Pose2Sim uses cam01..cam04); cameras with
//     active="0" are skipped.
// Errors (missing attributes, unparsable or non-finite numbers) are InputError naming the file
// and camera.

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/camera/camera.h"

namespace vbc {

std::vector<Camera> ReadQualisysCalibration(const std::filesystem::path& qca_file);

// Parses the XML text; `source` names it in errors.
std::vector<Camera> ParseQualisysCalibration(const std::string& xml, const std::string& source);

}  // namespace vbc
