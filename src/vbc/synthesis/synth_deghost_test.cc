// SynthTest (synth_test_util.h): deghosting, F_static's cameras, alternates and transition blends.
#include "vbc/synthesis/synth_test_util.h"

namespace vbc::synth_test {
namespace {

bool IsArm(uint8_t l) {
  return l >= static_cast<uint8_t>(BodyPart::kLeftUpperArm) && l <= static_cast<uint8_t>(BodyPart::kRightHand);
}

// Arm pixels in front of a torso pixel (4-neighbours, a depth jump of more than `jump_m`).
cv::Mat ArmOverTorsoEdge(const RasterBuffers& b, double jump_m) {
  cv::Mat edge = cv::Mat::zeros(b.height, b.width, CV_8UC1);
  for (int y = 1; y + 1 < b.height; ++y) {
    for (int x = 1; x + 1 < b.width; ++x) {
      const int i = b.Index(x, y);
      if (!IsArm(b.labels[i])) continue;
      for (const auto [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int j = b.Index(x + dx, y + dy);
        if (IsTorso(b.labels[j]) && b.depth[j] - b.depth[i] > jump_m) edge.at<uint8_t>(y, x) = 255;
      }
    }
  }
  return edge;
}

// One query frame: `pose` seen from `from` turned 6 degrees about the studio centre, so that the
// torso beside an arm's occluding edge in `from` is in view.
QueryEvaluation TurnedQuery(const Pose& pose, const Camera& from) {
  const Vec3d centre(0, 0.9, 0);
  const Vec3d eye = from.CenterInWorld();
  const Vec3d turned = centre + Eigen::AngleAxisd(6 * M_PI / 180, Vec3d::UnitY()) * (eye - centre);
  QueryEvaluation query;
  QueryFrame qf;
  qf.pose = pose;
  qf.camera = LookAtCamera("target", turned, centre, Vec3d::UnitY(), 45, kWidth, kHeight);
  query.frames = {qf};
  return query;
}

// Torso pixels (chest, abdomen) of a rendering.
cv::Mat TorsoMask(const RasterBuffers& b) {
  cv::Mat torso = cv::Mat::zeros(b.height, b.width, CV_8UC1);
  for (int y = 0; y < b.height; ++y) {
    for (int x = 0; x < b.width; ++x) torso.at<uint8_t>(y, x) = IsTorso(b.labels[b.Index(x, y)]) ? 255 : 0;
  }
  return torso;
}

TEST_F(SynthTest, DeghostingRemovesAPlantedGhost) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  // The frame-view with the longest edge of an arm in front of the torso.
  struct Best { int sequence = -1, frame = -1, camera = -1, edge = 0; } best;
  for (const SequenceInfo& seq : db.Sequences()) {
    for (int f = 0; f < seq.num_frames; ++f) {
      const Pose pose = db.LoadFramePose(seq.id, f, PoseKind::kTracked)->pose;
      for (int c = 0; c < db.NumCameras(); ++c) {
        const int edge = cv::countNonZero(ArmOverTorsoEdge(RenderPose(*actor_, pose, cameras[c], 1), 0.08));
        if (edge > best.edge) best = {seq.id, f, c, edge};
      }
    }
  }
  ASSERT_GE(best.edge, 20) << "no arm in front of the torso in the capture";
  std::string sequence_name;
  for (const SequenceInfo& s : db.Sequences()) {
    if (s.id == best.sequence) sequence_name = s.name;
  }
  const Pose source_pose = db.LoadFramePose(best.sequence, best.frame, PoseKind::kTracked)->pose;

  // Plant the ghost in a copy of the database: the arm and a 3 px band of torso beside its
  // occluding edge become pure green, as if the real arm were wider than the tracked one.
  const fs::path ghost_db = *dir_ / "db_ghost";
  CopyFolder(*dir_ / "db", ghost_db);
  const fs::path image_file = ghost_db / "images" / sequence_name / cameras[best.camera].name /
                              fmt::format("{:06d}.png", best.frame);
  ASSERT_TRUE(fs::exists(image_file)) << image_file;
  {
    const RasterBuffers b = RenderPose(*actor_, source_pose, cameras[best.camera], 1);
    const cv::Mat labels = LabelImage(b);
    cv::Mat band;
    cv::dilate(ArmOverTorsoEdge(b, 0.08), band, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
    cv::Mat image = cv::imread(image_file.string(), cv::IMREAD_COLOR);
    const cv::Mat mask = db.ReadMask(best.sequence, best.frame, best.camera);
    int planted = 0;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        const uint8_t l = labels.at<uint8_t>(y, x);
        if (mask.at<uint8_t>(y, x) && (IsArm(l) || (IsTorso(l) && band.at<uint8_t>(y, x)))) {
          image.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 255, 0);
          planted += IsTorso(l);
        }
      }
    }
    ASSERT_GT(planted, 40);
    ASSERT_TRUE(cv::imwrite(image_file.string(), image));
  }

  // Target: the same pose from a camera turned 6 degrees about the actor, so the torso beside the
  // arm's edge is in view; the plan's one frame names the planted view and the other cameras.
  const QueryEvaluation query = TurnedQuery(source_pose, cameras[best.camera]);
  const Vec3d eye = cameras[best.camera].CenterInWorld();
  auto ref = [&](int camera) {
    return Json{{"db_sequence", sequence_name}, {"db_sequence_id", best.sequence}, {"frame", best.frame},
                {"camera", cameras[camera].name}, {"camera_index", camera}};
  };
  Json others = Json::array();
  std::vector<int> order;
  for (int c = 0; c < db.NumCameras(); ++c) {
    if (c != best.camera) order.push_back(c);
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return (cameras[a].CenterInWorld() - eye).norm() < (cameras[b].CenterInWorld() - eye).norm();
  });
  for (int c : order) others.push_back(ref(c));
  const Json plan = {{"frames", Json::array({Json{{"target", 0}, {"how", "frame_to_sequence"}, {"match", ref(best.camera)},
                                                  {"other_cameras", others}}})}};

  const cv::Mat target_torso = TorsoMask(RenderPose(*actor_, source_pose, query.frames[0].camera, 1));
  const Database ghost = Database::Open(ghost_db, true);
  auto green_on_torso = [&](const Database& database, int deghost_px, int* ghost_pixels) {
    SynthOptions o;
    o.sources.deghost_px = deghost_px;
    o.shadows.lights = 0;
    const Synthesizer synth(o, database, *actor_, PlanOf(plan), query, "deghost_query");
    const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
    if (ghost_pixels) *ghost_pixels = r.stats.ghost_pixels;
    return CountGreen(r.bgr, target_torso);
  };
  int ghosts_off = 0, ghosts_on = 0;
  const int clean = green_on_torso(db, 0, nullptr);
  const int without = green_on_torso(ghost, 0, &ghosts_off);
  // deghost_px is in pixels of a 1296-wide image: 20 is 5 px in these 320-wide sources, wider than
  // the planted 3 px band.
  const int with = green_on_torso(ghost, 20, &ghosts_on);
  std::cout << "green pixels on the target torso: clean " << clean << ", planted ghost " << without
            << ", deghosted " << with << " (" << ghosts_on << " source pixels ignored)\n";
  EXPECT_EQ(clean, 0);
  EXPECT_EQ(ghosts_off, 0);
  EXPECT_GT(ghosts_on, 0);
  EXPECT_GT(without, 30) << "the planted ghost does not reach the target torso: the test has no teeth";
  EXPECT_LT(with, 0.2 * without);
}

// F_static weighs its cameras by the deghosting rule too: a facet's pixel centres near a view's
// occlusion edges count a quarter, and a point is taken from a view's band only where no camera
// sees it outside its band. A 3 px band of torso beside the arm's occluding edge is painted green
// in the view of the first database frame (F_static's frame) that shows the longest such edge, as
// if the real arm were wider than the tracked one; seen from a camera turned 6 degrees from it,
// less of the green reaches the static result's torso with deghosting on (the points no other
// camera sees inside its mask keep the painted view; before, deghost_px did not touch F_static).
TEST_F(SynthTest, StaticTextureAvoidsAPlantedGhost) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  const SequenceInfo first = db.Sequences().front();
  const Pose pose = db.LoadFramePose(first.id, 0, PoseKind::kTracked)->pose;
  int best_camera = -1, best_edge = 0;
  for (int c = 0; c < db.NumCameras(); ++c) {
    const int edge = cv::countNonZero(ArmOverTorsoEdge(RenderPose(*actor_, pose, cameras[c], 1), 0.08));
    if (edge > best_edge) best_edge = edge, best_camera = c;
  }
  ASSERT_GE(best_edge, 10) << "no arm in front of the torso in the first database frame";
  const fs::path ghost_db = *dir_ / "db_static_ghost";
  CopyFolder(*dir_ / "db", ghost_db);
  {
    const RasterBuffers b = RenderPose(*actor_, pose, cameras[best_camera], 1);
    cv::Mat band;
    cv::dilate(ArmOverTorsoEdge(b, 0.08), band, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
    const cv::Mat labels = LabelImage(b);
    const fs::path file = ghost_db / "images" / first.name / cameras[best_camera].name / "000000.png";
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << file;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        if (IsTorso(labels.at<uint8_t>(y, x)) && band.at<uint8_t>(y, x)) image.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 255, 0);
      }
    }
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }

  const QueryEvaluation query = TurnedQuery(pose, cameras[best_camera]);
  const cv::Mat target_torso = TorsoMask(RenderPose(*actor_, pose, query.frames[0].camera, 1));
  // Static mode uses none of the plan's frames: any frame of this database's plan will do.
  Json plan = Plan();
  plan["frames"] = Json::array({plan["frames"][0]});
  plan["frames"][0]["target"] = 0;
  const Database ghost = Database::Open(ghost_db, true);
  auto green_on_torso = [&](int deghost_px) {
    SynthOptions o;
    o.mode = SynthMode::kStatic;
    o.sources.deghost_px = deghost_px;
    o.shadows.lights = 0;
    const Synthesizer synth(o, ghost, *actor_, PlanOf(plan), query, "static_ghost_query");
    return CountGreen(synth.SynthesizeFrame(0, cv::Mat()).bgr, target_torso);
  };
  // deghost_px 20 is 5 px in these 320-wide sources, wider than the planted band. F_static takes
  // a band pixel only where no camera sees the point outside its band; most of the planted band
  // is torso that only the ghosted camera sees inside its mask, so the ghost shrinks but stays
  // (before F_static kept to the masks, other cameras' rims and hidden points stood in for it:
  // 111 -> 73 pixels).
  const int without = green_on_torso(0), with = green_on_torso(20);
  std::cout << "green pixels on the static result's torso: deghosting off " << without << ", on " << with << "\n";
  EXPECT_GT(without, 20) << "the planted ghost does not reach the target torso: the test has no teeth";
  EXPECT_LT(with, 0.95 * without);
}

// F_static's cameras vote: a camera whose image of the first database frame is wrong on the
// whole actor (painted green, as if its tracking error put every point on other texture) is
// outvoted wherever two other cameras see the point cleanly; taking the best-ranked camera alone
// copies it wherever that camera is the best. The fixture's 5 cameras are too far apart for three
// to see most points cleanly, so this films one frame with a ring of 10 at twice the size.
TEST_F(SynthTest, StaticTextureOutvotesACameraThatDisagrees) {
  const fs::path db_dir = *dir_ / "db_ring10";
  {
    std::vector<Camera> ring;
    for (int c = 0; c < 10; ++c) {
      const double a = 2 * M_PI * c / 10;
      ring.push_back(LookAtCamera(fmt::format("cam{:02d}", c), Vec3d(3.2 * std::sin(a), 1.4, 3.2 * std::cos(a)),
                                  Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 2 * kWidth, 2 * kHeight));
    }
    WriteCamerasJson(*dir_ / "ring10.json", ring);
    CaptureOptions capture;
    capture.rig = (*dir_ / "ring10.json").string();
    capture.motions = {"builtin:walk"};
    capture.frames = "1";
    capture.fps = 30;
    capture.quiet = true;
    fs::remove_all(db_dir);
    CaptureDatabase(capture, *actor_, db_dir);
  }
  const Database db = Database::Open(db_dir, true);
  const SequenceInfo first = db.Sequences().front();
  const std::vector<Camera> cameras = db.Cameras();
  const int painted = 0;
  {
    const fs::path file = db_dir / "images" / first.name / cameras[painted].name / "000000.png";
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << file;
    image.setTo(cv::Scalar(0, 255, 0), db.ReadMask(first.id, 0, painted) != 0);
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }
  const Pose pose = db.LoadFramePose(first.id, 0, PoseKind::kTracked)->pose;
  const QueryEvaluation query = TurnedQuery(pose, cameras[painted]);
  const RasterBuffers b = RenderPose(*actor_, pose, query.frames[0].camera, 1);
  cv::Mat actor = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  for (int i = 0; i < kWidth * kHeight; ++i) actor.data[i] = b.face_id[i] >= 0 ? 255 : 0;
  const Json match = {{"db_sequence", first.name}, {"db_sequence_id", first.id}, {"frame", 0},
                      {"camera", cameras[painted].name}, {"camera_index", painted}};
  const Json plan = {{"frames", Json::array({Json{{"target", 0}, {"how", "frame_to_sequence"}, {"match", match},
                                                  {"other_cameras", Json::array()}}})}};
  auto green_on_actor = [&](int vote) {
    SynthOptions o;
    o.mode = SynthMode::kStatic;
    o.shadows.lights = 0;
    o.f_static.vote = vote;
    const Synthesizer synth(o, db, *actor_, PlanOf(plan), query, "static_vote_query");
    return CountGreen(synth.SynthesizeFrame(0, cv::Mat()).bgr, actor);
  };
  const int actor_pixels = cv::countNonZero(actor), alone = green_on_actor(1), voted = green_on_actor(3);
  std::cout << "green pixels on the static result's actor (" << actor_pixels << "): the best camera alone " << alone
            << ", three cameras voting " << voted << "\n";
  EXPECT_GT(alone, actor_pixels / 4) << "the painted camera is rarely the best: the test has no teeth";
  EXPECT_LT(voted, alone / 2);
}

// F_static samples a camera only inside its (eroded) mask: the studio's backdrop, painted green
// outside the first frame's masks in every camera, must not show on the static result's actor.
TEST_F(SynthTest, StaticTextureKeepsToTheSourceMasks) {
  const Database db = Database::Open(*dir_ / "db", true);
  const SequenceInfo first = db.Sequences().front();
  const fs::path green_db = *dir_ / "db_static_backdrop";
  CopyFolder(*dir_ / "db", green_db);
  const std::vector<Camera> cameras = db.Cameras();
  for (int c = 0; c < db.NumCameras(); ++c) {
    const fs::path file = green_db / "images" / first.name / cameras[c].name / "000000.png";
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    const cv::Mat mask = db.ReadMask(first.id, 0, c);
    ASSERT_FALSE(image.empty()) << file;
    image.setTo(cv::Scalar(0, 255, 0), mask == 0);
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }
  const Pose pose = db.LoadFramePose(first.id, 0, PoseKind::kTracked)->pose;
  const QueryEvaluation query = TurnedQuery(pose, cameras[0]);
  const RasterBuffers b = RenderPose(*actor_, pose, query.frames[0].camera, 1);
  cv::Mat actor = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  for (int i = 0; i < kWidth * kHeight; ++i) actor.data[i] = b.face_id[i] >= 0 ? 255 : 0;
  Json plan = Plan();
  plan["frames"] = Json::array({plan["frames"][0]});
  plan["frames"][0]["target"] = 0;
  SynthOptions o;
  o.mode = SynthMode::kStatic;
  o.shadows.lights = 0;
  const Database green_backdrop = Database::Open(green_db, true);
  const Synthesizer synth(o, green_backdrop, *actor_, PlanOf(plan), query, "static_backdrop_query");
  const int green = CountGreen(synth.SynthesizeFrame(0, cv::Mat()).bgr, actor);
  std::cout << "green pixels on the static result's actor: " << green << " of " << cv::countNonZero(actor) << "\n";
  EXPECT_EQ(green, 0);
}

// Full mode combines the match's warp with its alternates' (other database frames). With the
// match's image painted green on the actor, one alternate only averages the green in (a mean of
// two: 1,131 of the 2,121 actor pixels stay green, 2,116 without alternates); with two, the
// colour farthest from the three's medoid weighs next to nothing where both alternates have the
// pixel (517 stay green: where only one has it). The alternates reach 1,005 of the actor's pixels
// (47%; 2,147 pixels and over half before the retargeter stopped raising the shoulders).
TEST_F(SynthTest, AlternatesOutvoteAMatchThatDisagrees) {
  const fs::path painted_db = *dir_ / "db_painted_match";
  CopyFolder(*dir_ / "db", painted_db);
  const Json plan = FramePlan(0);
  const Json& match = plan["frames"][0]["match"];
  ASSERT_EQ(plan["frames"][0]["alternates"].size(), 2u);
  const Database db = Database::Open(painted_db, true);
  {
    const fs::path file = ImageFile(painted_db, match);
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << file;
    image.setTo(cv::Scalar(0, 255, 0), db.ReadMask(match["db_sequence_id"], match["frame"], match["camera_index"]) != 0);
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }
  const QueryEvaluation eval = FrameQuery(0);
  auto synthesize = [&](int alternates) {
    SynthOptions o;
    o.shadows.lights = 0;
    o.head.enabled = false;
    o.body.alternates = alternates;
    const Synthesizer synth(o, db, *actor_, PlanOf(plan), eval, "first_frame_query");
    return synth.SynthesizeFrame(0, cv::Mat());
  };
  const FrameSynthResult alone = synthesize(0), one = synthesize(1), two = synthesize(2);
  const cv::Mat actor = alone.alpha == 255;
  const int green_alone = CountGreen(alone.bgr, actor), green_one = CountGreen(one.bgr, actor),
            green_two = CountGreen(two.bgr, actor);
  std::cout << "green pixels on the actor (" << cv::countNonZero(actor) << "): the match alone " << green_alone
            << ", with one alternate " << green_one << ", with two " << green_two << "\n";
  EXPECT_GT(green_alone, cv::countNonZero(actor) / 2) << "the painted match must fill most of the actor";
  EXPECT_EQ(alone.stats.alternate_pixels, 0);
  EXPECT_GT(two.stats.alternate_pixels, 2 * cv::countNonZero(actor) / 5);
  EXPECT_LT(green_two, green_alone / 3);
  EXPECT_LT(green_two, green_one / 2);
}

// Transition blending mixes the partner into the frame by its weight. The partner's database frame
// is painted one colour in every camera (inside the masks); without relighting its warp is that
// colour, so a blended pixel is (1 - w) x the unblended one + w x the colour (without Poisson
// blending and colour fits, which would carry the change beyond the blended pixels).
TEST_F(SynthTest, TransitionBlendMixesThePartnerByItsWeight) {
  const Json full_plan = Plan();
  int t = -1;
  for (size_t i = 0; i < full_plan["frames"].size() && t < 0; ++i) {
    const Json& tr = full_plan["frames"][i]["transition"];
    if (tr.is_object() && tr["partner_weight"].get<double>() > 0.2 && tr["partner_weight"].get<double>() < 0.8 &&
        tr["partner"]["db_sequence"] != full_plan["frames"][i]["match"]["db_sequence"])
      t = static_cast<int>(i);
  }
  ASSERT_GE(t, 0) << "the fixture's plan has no transition to test";
  const Json plan = FramePlan(t, true);
  const Json partner = plan["frames"][0]["transition"]["partner"];
  const double w = plan["frames"][0]["transition"]["partner_weight"];
  const fs::path painted_db = *dir_ / "db_painted_partner";
  CopyFolder(*dir_ / "db", painted_db);
  const Database db = Database::Open(painted_db, true);
  const cv::Vec3b colour(30, 200, 90);
  for (int c = 0; c < db.NumCameras(); ++c) {
    Json ref = partner;
    ref["camera"] = db.Cameras()[c].name;
    const fs::path file = ImageFile(painted_db, ref);
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << file;
    image.setTo(cv::Scalar(colour[0], colour[1], colour[2]), db.ReadMask(partner["db_sequence_id"], partner["frame"], c) != 0);
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }
  const QueryEvaluation eval = FrameQuery(t);
  auto synthesize = [&](bool blend, bool flow) {
    SynthOptions o;
    o.shadows.lights = 0;
    o.head.enabled = false;
    o.relight.enabled = false;
    o.body.alternates = 0;
    o.body.color_adjust = false;
    o.f_static.poisson = false;  // F_static's pixels then stay as they are
    o.transition.enabled = blend;
    o.transition.flow = flow;
    const Synthesizer synth(o, db, *actor_, PlanOf(plan), eval, "transition_query");
    return synth.SynthesizeFrame(0, cv::Mat());
  };
  const FrameSynthResult plain = synthesize(false, false);
  EXPECT_FALSE(plain.stats.blended);
  const int actor = cv::countNonZero(plain.alpha == 255);
  for (const bool flow : {false, true}) {
    SCOPED_TRACE(flow ? "aligned by flow" : "unaligned");
    const FrameSynthResult blended = synthesize(true, flow);
    EXPECT_TRUE(blended.stats.blended);
    int changed = 0, as_weighted = 0;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        if (plain.alpha.at<uint8_t>(y, x) != 255) continue;
        const cv::Vec3b a = plain.bgr.at<cv::Vec3b>(y, x), b = blended.bgr.at<cv::Vec3b>(y, x);
        if (a == b) continue;
        ++changed;
        bool close = true;
        for (int k = 0; k < 3; ++k) close &= std::abs(b[k] - ((1 - w) * a[k] + w * colour[k])) <= 1.01;
        as_weighted += close;
      }
    }
    std::cout << "partner weight " << w << ": " << changed << " of " << actor << " actor pixels blended, "
              << as_weighted << " as (1 - w) x frame + w x partner\n";
    EXPECT_GT(changed, actor / 2);
    // Aligned, the flow's bilinear resampling mixes the black outside the partner's pixels into its
    // border pixels (1,595 of 1,780 follow the formula); unaligned all but a few do (1,920 of 1,925).
    EXPECT_GE(as_weighted, (flow ? 0.85 : 0.99) * changed);
  }
}

}  // namespace
}  // namespace vbc::synth_test
