// Viewer of retrieval plans (plan.json, see plan_io.h): a readable text report for `vbc plan show`
// and a timeline image in the style of Fig. 3 of Xu et al., "Video-based Characters" (SIGGRAPH
// 2011): target frames run left to right, each stretch coloured by the database sequence and
// camera it was retrieved from, sequence-to-sequence stretches solid and frame-to-sequence
// stretches hatched.
//
// Both work on a Plan (plan.h, read by ReadPlan) rather than on RetrievalPlan, so that a plan file
// can be viewed without the database it came from. Sections a plan lacks are left out.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "vbc/retrieval/plan.h"

namespace vbc {

// Multi-line text of a plan: a header (database, query, frames, the paper's share
// "frame-to-sequence : sequence-to-sequence = 1:X.XX", sequences, transitions, holds,
// ms_per_frame, stage_ms), the table of chosen sequences (index, target range, length, database
// sequence, camera, database frame range, Lambda, E_dis, mean rank), the transitions, the
// frame-to-sequence stretches with their holds and held sources, and with `per_frame` one line per
// target frame (target, how, match sequence/frame/camera, rank, V, D, head source, transition
// partner and weight).
std::string PlanText(const Plan& plan, bool per_frame);

struct PlanTimelineOptions {
  // Width of one target frame, pixels; >= 0. 0 = automatic: the frame axis is ~1600 px wide.
  // Whatever is asked, the frame axis is capped at kMaxPlotWidth pixels (several frames per pixel
  // for long plans).
  int pixels_per_frame = 0;
  // Height of the match and head rows, pixels; in [12, 200]. The V plot is twice as high.
  int row_height = 28;

  static constexpr int kAutomaticPlotWidth = 1600;
  static constexpr int kMaxPlotWidth = 3800;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// Where DrawPlanTimeline puts things (image pixels), for tests and for callers annotating it.
struct PlanTimelineLayout {
  cv::Size size;                // of the whole image
  int plot_left = 0;            // x of the left edge of target frame 0
  int plot_width = 0;           // pixels covered by the target frames
  double pixels_per_frame = 0;  // < 1 for long plans
  int frames = 0;
  cv::Rect match_row;       // colour of the match's database sequence + camera per frame
  cv::Rect transition_row;  // transition windows
  cv::Rect head_row;        // colour of the head source per frame
  cv::Rect v_row;           // line plot of the match's V
  // x of the centre of target frame `target` (clamped to the plot).
  int FrameCentreX(int target) const;
};

PlanTimelineLayout LayoutPlanTimeline(const PlanTimelineOptions& options, const Plan& plan);

// The timeline colour (BGR) of a database sequence seen from one camera: golden-ratio hue steps
// over the (db_sequence_id, camera_index) pairs the plan uses, in sorted order, so that colours are
// distinct within a plan and the same every time it is drawn. Grey for a pair the plan never uses.
cv::Scalar PlanSourceColour(const Plan& plan, int db_sequence_id, int camera_index);

// Draws the retrieval timeline: a title and a legend (database sequence + camera per colour);
// the match row with sequence-to-sequence stretches as solid bars labelled with their index and
// frame-to-sequence stretches hatched, with hold starts as dark ticks; the transition windows as
// brackets filled with the per-frame blend of the two sources; the head source row; a line plot
// of the match's V; the frame axis with ticks every 1/2/5 x 10^k frames as fits. BGR CV_8UC3.
cv::Mat DrawPlanTimeline(const PlanTimelineOptions& options, const Plan& plan);

// Writes DrawPlanTimeline to a .png or .jpg file atomically; InputError naming the path on failure.
void WritePlanTimeline(const PlanTimelineOptions& options, const Plan& plan,
                       const std::filesystem::path& path);

}  // namespace vbc
