// SynthTest (synth_test_util.h): the surface check, head sources, alpha and its band, ground shadows.
#include "vbc/synthesis/synth_test_util.h"

namespace vbc::synth_test {
namespace {

// The surface check: a source that sees the actor from behind cannot give the target's front.
// Without the check MLS extrapolates the few constraints both views share (the flanks) over the
// whole torso and copies the back onto the front; with it only surface the source sees is used.
TEST_F(SynthTest, SurfaceCheckKeepsTheBackOffTheFront) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  const SequenceInfo seq = db.Sequences().front();
  const int camera = 0;
  const Pose pose = db.LoadFramePose(seq.id, 0, PoseKind::kTracked)->pose;
  const Vec3d centre(0, 0.9, 0);
  const Vec3d eye = cameras[camera].CenterInWorld();
  const Vec3d opposite = centre + Eigen::AngleAxisd(M_PI, Vec3d::UnitY()) * (eye - centre);
  QueryEvaluation query;
  QueryFrame qf;
  qf.pose = pose;
  qf.camera = LookAtCamera("target", opposite, centre, Vec3d::UnitY(), 45, kWidth, kHeight);
  query.frames = {qf};
  const Json match = {{"db_sequence", seq.name}, {"db_sequence_id", seq.id}, {"frame", 0},
                      {"camera", cameras[camera].name}, {"camera_index", camera}};
  const Json plan = {{"frames", Json::array({Json{{"target", 0}, {"how", "frame_to_sequence"}, {"match", match},
                                                  {"other_cameras", Json::array()}}})}};
  // Target torso pixels (query mesh labels), and how many of them each run takes from the match.
  const RasterBuffers target = RenderPose(*actor_, qf.pose, qf.camera, 1);
  cv::Mat torso = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) torso.at<uint8_t>(y, x) = IsTorso(target.labels[target.Index(x, y)]) ? 255 : 0;
  }
  const int torso_pixels = cv::countNonZero(torso);
  ASSERT_GT(torso_pixels, 500);
  // Pixels each run takes from the match: on the torso, and in all.
  struct Taken { int torso = 0, all = 0, rejected = 0; };
  auto from_match = [&](int surface_px) {
    SynthOptions o;
    o.warp.surface_px = surface_px;
    o.shadows.lights = 0;
    o.debug_layers = true;
    const Synthesizer synth(o, db, *actor_, PlanOf(plan), query, "surface_query");
    const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
    cv::Mat match_pixels;
    cv::inRange(r.debug_sources, cv::Scalar(60, 180, 60), cv::Scalar(60, 180, 60), match_pixels);
    return Taken{cv::countNonZero(match_pixels & torso), cv::countNonZero(match_pixels), r.stats.hidden_pixels};
  };
  const Taken off = from_match(0), on = from_match(10);
  std::cout << "taken from the opposite camera: " << off.all << " pixels (" << off.torso << " of " << torso_pixels
            << " torso pixels) without the surface check, " << on.all << " (" << on.torso << ") with it, "
            << on.rejected << " rejected\n";
  EXPECT_EQ(off.rejected, 0);
  // (23 torso pixels since the retargeter stopped raising the shoulders; 50+ before.)
  EXPECT_GT(off.torso, 15) << "no back copied onto the front torso: the test has no teeth";
  // The torso is 20 cm deep: nothing of its back may stand in for its front. What stays elsewhere
  // is surface both cameras see at grazing angles (flanks of thin limbs).
  EXPECT_EQ(on.torso, 0);
  EXPECT_GT(on.rejected, off.all / 3);
  EXPECT_LT(on.all, 0.6 * off.all);
}

// The head source is used when the target sees the face, not when it sees the back of the head.
TEST_F(SynthTest, HeadSourceOnlyWhereTheFaceIsSeen) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  const SequenceInfo seq = db.Sequences().front();
  const Pose pose = db.LoadFramePose(seq.id, 0, PoseKind::kTracked)->pose;
  auto ref = [&](int camera) {
    return Json{{"db_sequence", seq.name}, {"db_sequence_id", seq.id}, {"frame", 0},
                {"camera", cameras[camera].name}, {"camera_index", camera}};
  };
  const Json plan = {{"frames", Json::array({Json{{"target", 0}, {"how", "frame_to_sequence"}, {"match", ref(0)},
                                                  {"head", ref(1)}, {"other_cameras", Json::array()}}})}};
  // The actor faces +Z at rest; the sequence's first frame is close to that.
  auto head_pixels = [&](const Vec3d& eye, double face_share) {
    QueryEvaluation query;
    QueryFrame qf;
    qf.pose = pose;
    qf.camera = LookAtCamera("target", eye, Vec3d(0, 1.5, 0), Vec3d::UnitY(), 30, kWidth, kHeight);
    query.frames = {qf};
    SynthOptions o;
    o.head.face_share = face_share;
    o.shadows.lights = 0;
    const Synthesizer synth(o, db, *actor_, PlanOf(plan), query, "head_query");
    const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
    for (const auto& [label, n] : r.stats.filled_by) {
      if (label == "head") return n;
    }
    return 0;
  };
  const Vec3d front(0, 1.6, 3), back(0, 1.6, -3);
  EXPECT_GT(head_pixels(front, 0.2), 50);
  EXPECT_EQ(head_pixels(back, 0.2), 0);
  EXPECT_GT(head_pixels(back, 0), 0) << "the paper's rule (0) takes the head source regardless";
}

// Alpha: the query mesh's coverage inside its silhouette (opaque but for the rim's partly covered
// pixels), the warped source masks only in the band around it that the options give.
TEST_F(SynthTest, AlphaIsTheMeshCoverageInsideAndTheWarpedMasksInTheBand) {
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const RasterBuffers b = RenderPose(*actor_, eval.frames[0].pose, eval.frames[0].camera, 2);
  cv::Mat opaque = cv::Mat::zeros(kHeight, kWidth, CV_8UC1), covered = opaque.clone();
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (b.labels[b.Index(x, y)] == kNoBodyPart) continue;
      covered.at<uint8_t>(y, x) = b.coverage[b.Index(x, y)] > 0 ? 255 : 0;
      opaque.at<uint8_t>(y, x) = b.coverage[b.Index(x, y)] == 255 ? 255 : 0;
    }
  }
  ASSERT_GT(cv::countNonZero(opaque), 500);
  auto alpha_of = [&](int band, int band_inside) {
    SynthOptions o;
    o.alpha.band_px = band;
    o.alpha.band_inside_px = band_inside;
    o.shadows.lights = 0;
    const Synthesizer synth(o, db, *actor_, PlanOf(Plan()), eval, *dir_ / "query.json");
    return synth.SynthesizeFrame(0, cv::Mat()).alpha;
  };
  cv::Mat band3;
  cv::dilate(covered, band3, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
  const cv::Mat by_default = alpha_of(3, 0), coverage_only = alpha_of(0, 0), straddling = alpha_of(3, 3);
  const int frayed = cv::countNonZero((by_default != 255) & opaque);
  EXPECT_LE(frayed, 0.01 * cv::countNonZero(opaque)) << "only holes are not opaque inside";
  EXPECT_EQ(cv::countNonZero((by_default > 0) & ~band3), 0);
  EXPECT_EQ(cv::countNonZero((coverage_only > 0) & ~covered), 0);
  // The paper's band straddling the silhouette lets the warped masks fray its inner rim.
  EXPECT_GT(cv::countNonZero((straddling != 255) & opaque), frayed + 20);
  SynthOptions bad;
  bad.alpha.band_inside_px = -1;
  EXPECT_THROW(bad.Check(), InputError);
}

// The pixels the query mesh covers less than half of lie outside the silhouette, where no warp
// looks with the band off. They take F_static's colour and keep the mesh's coverage as alpha in
// every mode (before, full and best-frame mode dropped them to the background).
TEST_F(SynthTest, PartlyCoveredEdgePixelsKeepTheMeshCoverage) {
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const RasterBuffers b = RenderPose(*actor_, eval.frames[0].pose, eval.frames[0].camera, 2);
  cv::Mat coverage = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (b.labels[b.Index(x, y)] != kNoBodyPart) coverage.at<uint8_t>(y, x) = b.coverage[b.Index(x, y)];
    }
  }
  const cv::Mat faint = (coverage > 0) & (coverage < 128);
  ASSERT_GT(cv::countNonZero(faint), 20);
  for (SynthMode mode : {SynthMode::kFull, SynthMode::kBestFrame, SynthMode::kStatic}) {
    SCOPED_TRACE(ToString(mode));
    SynthOptions o;
    o.mode = mode;
    o.alpha.band_px = 0;
    o.shadows.lights = 0;
    const Synthesizer synth(o, db, *actor_, PlanOf(Plan()), eval, *dir_ / "query.json");
    const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
    EXPECT_EQ(cv::countNonZero((r.alpha != coverage) & faint), 0);
    if (mode != SynthMode::kStatic) EXPECT_GT(r.stats.static_edge_pixels, 0);
  }
}

// The band outside the query mesh's silhouette shows what the mesh lacks, and only that. With
// source masks that are exactly the tracked meshes' silhouettes there is nothing the mesh lacks:
// alpha outside the silhouette is the mesh's own partial coverage, although the warp maps some of
// those pixels onto the source's actor (where the tracked and the query mesh disagree). With a
// 2-pixel fringe of green "hair" planted around every source's head, beyond its mesh, the hair
// shows in the band around the target's head.
TEST_F(SynthTest, AlphaBandShowsWhatTheMeshLacks) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  const fs::path exact_db = *dir_ / "db_exact_masks", hair_db = *dir_ / "db_hair";
  CopyFolder(*dir_ / "db", exact_db);
  CopyFolder(*dir_ / "db", hair_db);
  int hair_pixels = 0;
  for (const SequenceInfo& seq : db.Sequences()) {
    for (int f = 0; f < seq.num_frames; ++f) {
      const Pose pose = db.LoadFramePose(seq.id, f, PoseKind::kTracked)->pose;
      for (int c = 0; c < db.NumCameras(); ++c) {
        const RasterBuffers b = RenderPose(*actor_, pose, cameras[c], 1);
        const cv::Mat labels = LabelImage(b);
        const cv::Mat mesh = labels != kNoBodyPart;
        cv::Mat fringe;
        cv::dilate(labels == static_cast<uint8_t>(BodyPart::kHead), fringe,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
        fringe &= ~mesh;
        hair_pixels += cv::countNonZero(fringe);
        const fs::path rel = fs::path(seq.name) / cameras[c].name / fmt::format("{:06d}.png", f);
        ASSERT_TRUE(fs::exists(exact_db / "masks" / rel)) << rel;
        ASSERT_TRUE(cv::imwrite((exact_db / "masks" / rel).string(), mesh));
        ASSERT_TRUE(cv::imwrite((hair_db / "masks" / rel).string(), mesh | fringe));
        cv::Mat image = cv::imread((hair_db / "images" / rel).string(), cv::IMREAD_COLOR);
        ASSERT_FALSE(image.empty()) << rel;
        image.setTo(cv::Scalar(0, 255, 0), fringe);
        ASSERT_TRUE(cv::imwrite((hair_db / "images" / rel).string(), image));
      }
    }
  }
  ASSERT_GT(hair_pixels, 1000);

  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const Database exact = Database::Open(exact_db, true), hair = Database::Open(hair_db, true);
  SynthOptions o;
  o.shadows.lights = 0;
  int misplaced = 0, covered_outside = 0, hair_shown = 0;
  for (int t : {0, 20, 40}) {
    const RasterBuffers b = RenderPose(*actor_, eval.frames[t].pose, eval.frames[t].camera, 2);
    cv::Mat coverage(kHeight, kWidth, CV_8UC1), outside(kHeight, kWidth, CV_8UC1), head(kHeight, kWidth, CV_8UC1);
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        const int i = b.Index(x, y);
        const bool labelled = b.labels[i] != kNoBodyPart;
        coverage.at<uint8_t>(y, x) = labelled ? b.coverage[i] : 0;
        outside.at<uint8_t>(y, x) = labelled && b.coverage[i] >= 128 ? 0 : 255;
        head.at<uint8_t>(y, x) = b.labels[i] == static_cast<uint8_t>(BodyPart::kHead) ? 255 : 0;
      }
    }
    cv::Mat near_head;
    cv::dilate(head, near_head, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
    {
      const Synthesizer synth(o, exact, *actor_, PlanOf(Plan()), eval, *dir_ / "query.json");
      const FrameSynthResult r = synth.SynthesizeFrame(t, cv::Mat());
      misplaced += cv::countNonZero((r.alpha > coverage) & outside);
      covered_outside += cv::countNonZero((coverage > 0) & outside);
    }
    {
      const Synthesizer synth(o, hair, *actor_, PlanOf(Plan()), eval, *dir_ / "query.json");
      const FrameSynthResult r = synth.SynthesizeFrame(t, cv::Mat());
      hair_shown += CountGreen(r.bgr, outside & near_head & (r.alpha > 128));
    }
  }
  std::cout << "alpha above the mesh's coverage outside the silhouette: " << misplaced << " pixels (exact masks; "
            << covered_outside << " partly covered there); planted hair shown in the band: " << hair_shown << "\n";
  EXPECT_GT(covered_outside, 100);
  EXPECT_EQ(misplaced, 0);
  EXPECT_GT(hair_shown, 30);
}

// In the alpha band the alternates vote: "hair" planted beyond the head mesh of the match's view
// alone, as a tracking error spills in one source, shows with the match alone (73 pixels over six
// frames) and is voted down by two alternates whose views lack it (none: the median of three
// masks). Hair that every source shows stays (AlphaBandShowsWhatTheMeshLacks).
TEST_F(SynthTest, AlternatesVoteDownOneSourcesSpillInTheBand) {
  const Json full_plan = Plan();
  const std::vector<int> frames = {0, 10, 20, 30, 40, 50};
  const fs::path spill_db = *dir_ / "db_spill";
  CopyFolder(*dir_ / "db", spill_db);
  const Database db = Database::Open(spill_db, true);
  // The fringe around the head of each tested frame's match view, in that view only.
  for (int t : frames) {
    const Json& match = full_plan["frames"][t]["match"];
    const int seq = match["db_sequence_id"], frame = match["frame"], camera = match["camera_index"];
    const Pose pose = db.LoadFramePose(seq, frame, PoseKind::kTracked)->pose;
    const cv::Mat labels = LabelImage(RenderPose(*actor_, pose, db.Cameras()[camera], 1));
    cv::Mat fringe;
    cv::dilate(labels == static_cast<uint8_t>(BodyPart::kHead), fringe, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    fringe &= labels == kNoBodyPart;
    const fs::path rel = fs::path(match["db_sequence"].get<std::string>()) / match["camera"].get<std::string>() /
                         fmt::format("{:06d}.png", frame);
    cv::Mat mask = cv::imread((spill_db / "masks" / rel).string(), cv::IMREAD_GRAYSCALE);
    cv::Mat image = cv::imread((spill_db / "images" / rel).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(mask.empty() || image.empty()) << rel;
    mask.setTo(255, fringe);
    image.setTo(cv::Scalar(0, 255, 0), fringe);
    ASSERT_TRUE(cv::imwrite((spill_db / "masks" / rel).string(), mask));
    ASSERT_TRUE(cv::imwrite((spill_db / "images" / rel).string(), image));
  }
  int alone = 0, voted = 0;
  for (int t : frames) {
    const Json plan = FramePlan(t);
    ASSERT_EQ(plan["frames"][0]["alternates"].size(), 2u);
    const QueryEvaluation eval = FrameQuery(t);
    const RasterBuffers b = RenderPose(*actor_, eval.frames[0].pose, eval.frames[0].camera, 2);
    cv::Mat outside(kHeight, kWidth, CV_8UC1);
    for (int i = 0; i < kWidth * kHeight; ++i)
      outside.data[i] = b.labels[i] != kNoBodyPart && b.coverage[i] >= 128 ? 0 : 255;
    auto spill_shown = [&](int alternates) {
      SynthOptions o;
      o.shadows.lights = 0;
      o.head.enabled = false;
      o.body.alternates = alternates;
      const Synthesizer synth(o, db, *actor_, PlanOf(plan), eval, "spill_query");
      const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
      return CountGreen(r.bgr, outside & (r.alpha > 128));
    };
    alone += spill_shown(0);
    voted += spill_shown(2);
  }
  std::cout << "one source's spill shown in the band: the match alone " << alone << ", with two alternates " << voted << "\n";
  EXPECT_GT(alone, 20);
  EXPECT_LT(voted, alone / 4);
}

// Ground shadows fall away from the main light: the darkened background pixels lie on the side of
// the actor's feet opposite the light, and move over when the light does.
TEST_F(SynthTest, GroundShadowFallsAwayFromTheLight) {
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const Camera& camera = eval.frames[0].camera;
  const Vec3d root = eval.frames[0].pose.root_translation;
  const Vec3d feet(root.x(), 0, root.z());
  const cv::Mat grey(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  // Image direction of the shadow: centroid of darkened pixels off the actor minus the feet.
  auto shadow_offset = [&](const Vec3d& light) -> Vec2d {
    SynthOptions o;
    o.scene.light_dir = light;
    o.shadows.strength = 0.5;
    const Synthesizer synth(o, db, *actor_, PlanOf(Plan()), eval, *dir_ / "query.json");
    const FrameSynthResult r = synth.SynthesizeFrame(0, grey);
    double sx = 0, sy = 0;
    int n = 0;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        // The actor is opaque; the shadow is in the alpha too, half transparent at this strength.
        if (r.alpha.at<uint8_t>(y, x) > 200 || r.bgr.at<cv::Vec3b>(y, x)[1] > 118) continue;
        sx += x, sy += y, ++n;
      }
    }
    EXPECT_GT(n, 30) << "no shadow";
    Vec2d f;
    EXPECT_TRUE(camera.Project(feet, &f));
    return Vec2d(sx / std::max(1, n), sy / std::max(1, n)) - f;
  };
  // Where the shadow of a light from `light` should go: from the feet along the floor, away.
  auto expected = [&](const Vec3d& light) -> Vec2d {
    Vec2d f, g;
    EXPECT_TRUE(camera.Project(feet, &f));
    EXPECT_TRUE(camera.Project(feet - 0.5 * Vec3d(light.x(), 0, light.z()).normalized(), &g));
    return (g - f).normalized();
  };
  const Vec3d key(0.55, 0.75, 0.60), mirrored(-0.55, 0.75, -0.60);
  const Vec2d a = shadow_offset(key), b = shadow_offset(mirrored);
  std::cout << "shadow offset from the feet: " << a.transpose() << " px (key light), " << b.transpose()
            << " px (mirrored light)\n";
  EXPECT_GT(a.normalized().dot(expected(key)), 0.7);
  EXPECT_GT(b.normalized().dot(expected(mirrored)), 0.7);
}

// One shadow light without spread is a point light: its ground shadow is hard, at the target's
// resolution (no pixel off the actor between lit and fully shadowed). Shadows rendered at half
// resolution and blurred had a penumbra of several pixels whatever the light.
TEST_F(SynthTest, PointLightCastsAHardGroundShadow) {
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const cv::Mat grey(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  SynthOptions o;
  o.shadows.lights = 1;
  o.shadows.spread_deg = 0;
  o.shadows.strength = 0.5;
  const Synthesizer synth(o, db, *actor_, PlanOf(Plan()), eval, *dir_ / "query.json");
  const FrameSynthResult r = synth.SynthesizeFrame(0, grey);
  int lit = 0, shadowed = 0, between = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (r.alpha.at<uint8_t>(y, x) > 0) continue;  // the actor and its alpha band
      const int g = r.bgr.at<cv::Vec3b>(y, x)[1];
      if (g == 128) ++lit;
      else if (g == 64) ++shadowed;
      else ++between;
    }
  }
  std::cout << "off the actor: " << lit << " lit, " << shadowed << " in full shadow, " << between << " between\n";
  EXPECT_GT(shadowed, 100);
  EXPECT_EQ(between, 0);
}

}  // namespace
}  // namespace vbc::synth_test
