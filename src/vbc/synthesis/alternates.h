// Alternates' fusion (full mode, an addition to the paper): the warps of other database frames'
// best candidates (the plan's alternates) err differently from the match's, so their robust mean
// is nearer the truth. Where the match filled a pixel its colour and those of the alternates that
// have the pixel are combined; where nothing has filled it yet, those of the alternates. In the
// alpha band outside the silhouette the alternates vote on the match's alpha.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/synthesis/part_warp.h"
#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

// Spread of the alternates' robust weights, 8-bit levels: a source whose colour is farther than
// this from the others' medoid counts little.
constexpr float kAlternateSigma = 15.0f;

// One colour from the sources' colours of a pixel (not empty): the colour itself, the mean of
// two, or for three and more the mean weighted by exp(-d^2 * inv_two_sigma_sq), d the RMS
// distance over the channels to the medoid.
cv::Vec3b CombineColours(const std::vector<cv::Vec3f>& colours, float inv_two_sigma_sq);

// Fuses the alternates' warps `warps` (relit like every warp) into `canvas` over canvas->want:
// `matched` (CV_8UC1) marks the pixels the match filled. Colours only at the query mesh's covered
// pixels; two colours are averaged, three or more weighted by their distance d (RMS over the
// channels) to their medoid, exp(-d^2 / (2 kAlternateSigma^2)). `label` names the source in the
// statistics.
void FuseAlternates(const TargetView& tv, const std::vector<WarpOut>& warps, const cv::Mat& matched,
                    const std::string& label, FrameCanvas* canvas);

}  // namespace vbc::synthesis
