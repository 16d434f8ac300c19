#include "vbc/synthesis/transition_blend.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "vbc/synthesis/body.h"

namespace vbc::synthesis {

namespace {

// The partner's colours `partner` (and its valid pixels) moved onto the frame's `frame_bgr` by
// DIS optical flow, all three over the same box.
void AlignByFlow(const cv::Mat& frame_bgr, const cv::Mat& partner, const cv::Mat& partner_valid, cv::Mat* aligned,
                 cv::Mat* aligned_valid) {
  cv::Mat g1, g2, flow;
  cv::cvtColor(frame_bgr, g1, cv::COLOR_BGR2GRAY);
  cv::cvtColor(partner, g2, cv::COLOR_BGR2GRAY);
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_FAST);
  dis->calc(g1, g2, flow);
  cv::Mat map(frame_bgr.size(), CV_32FC2);
  for (int y = 0; y < map.rows; ++y) {
    for (int x = 0; x < map.cols; ++x) {
      const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
      map.at<cv::Vec2f>(y, x) = cv::Vec2f(x + f[0], y + f[1]);
    }
  }
  cv::remap(partner, *aligned, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::remap(partner_valid, *aligned_valid, map, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT);
}

}  // namespace

bool BlendTransition(const SynthContext& ctx, FrameState* frame) {
  const PlanFrame& pf = *frame->plan;
  if (!ctx.options.transition.enabled || !pf.partner || !(pf.partner_weight > 0)) return false;
  const TargetView& tv = frame->tv;
  FrameCanvas& canvas = frame->canvas;
  const int w = tv.view.width, h = tv.view.height;
  FrameCanvas partner;
  partner.acc = cv::Mat::zeros(h, w, CV_8UC3);
  partner.valid = cv::Mat::zeros(h, w, CV_8UC1);
  partner.alpha_warp = cv::Mat::zeros(h, w, CV_8UC1);
  partner.want = canvas.want;
  BodySources sources;
  sources.match = *pf.partner;
  // The partner's frame seen by the same cameras, in the same order of closeness.
  std::vector<int> order = {frame->match.camera};
  for (const SourceRef& r : frame->others) order.push_back(r.camera);
  for (int c : order) {
    if (c != pf.partner->camera) sources.others.push_back({pf.partner->sequence_id, pf.partner->frame, c});
  }
  // The partner needs only its main pixels: where it has none the frame keeps its own.
  if (sources.others.size() > 2) sources.others.resize(2);
  sources.alternates = &frame->alternates;
  sources.label = "partner";
  PaintBody(ctx, tv, sources, &partner);
  // Both warps follow the query mesh, so they are aligned but for their sources' tracking
  // errors. With TransitionOptions::flow (the paper) the partner is first moved onto the frame by
  // optical flow over the actor's box.
  const cv::Rect box = (cv::boundingRect(canvas.want) + cv::Size(32, 32) - cv::Point(16, 16)) & cv::Rect(0, 0, w, h);
  if (box.width >= 16 && box.height >= 16) {
    cv::Mat aligned, aligned_valid;
    if (!ctx.options.transition.flow) {
      aligned = partner.acc(box);
      aligned_valid = partner.valid(box);
    } else {
      AlignByFlow(canvas.acc(box), partner.acc(box), partner.valid(box), &aligned, &aligned_valid);
    }
    const float wp = static_cast<float>(pf.partner_weight);
    for (int y = 0; y < box.height; ++y) {
      for (int x = 0; x < box.width; ++x) {
        if (!canvas.valid.at<uint8_t>(box.y + y, box.x + x) || !aligned_valid.at<uint8_t>(y, x)) continue;
        cv::Vec3b& a = canvas.acc.at<cv::Vec3b>(box.y + y, box.x + x);
        const cv::Vec3b& b = aligned.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) a[k] = cv::saturate_cast<uint8_t>((1 - wp) * a[k] + wp * b[k]);
      }
    }
  }
  canvas.stats.blended = true;
  return true;
}

}  // namespace vbc::synthesis
