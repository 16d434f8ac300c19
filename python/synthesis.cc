// vbc.Synthesizer and vbc.synthesize: frames of a plan (paper §6) into numpy arrays, as
// `vbc synth` renders them (the same setup: synthesis/synth_setup.h), without writing files.
#include <pybind11/stl.h>

#include <optional>

#include "vbc/synthesis/synth_options_json.h"
#include "vbc/synthesis/synth_setup.h"
#include "vbc/util/parallel.h"
#include "vbc_python.h"

namespace vbc::python {
namespace fs = std::filesystem;
namespace {

// A path argument that may be None (empty).
fs::path OptionalPath(const py::object& path) {
  return path.is_none() ? fs::path() : PathArg(path);
}

// `options`: None, a dict shaped like summary.json's "options" (whole or in part), or the path of
// such a JSON file or of a summary.json, as `vbc synth --options` reads them.
void ApplyTuning(const py::object& tuning, SynthSetupOptions* options) {
  if (tuning.is_none()) return;
  Json json;
  std::string source = "options";
  if (py::isinstance<py::dict>(tuning)) {
    json = ToJson(tuning);
  } else {
    const fs::path file = PathArg(tuning);
    json = ReadSynthOptionsJson(file);
    source = file.string();
  }
  options->synth = SynthOptionsFromJson(json, source, options->synth);
  const SceneOptionsGiven given = SceneGivenBy(json);
  options->shadow_light_given = given.light_dir;
  options->background_color_given = given.background_color;
}

class PySynthesizer {
 public:
  PySynthesizer(const py::object& plan_arg, const std::string& mode, const py::object& background,
                const py::object& database, const py::object& actor, int threads, const py::object& tuning)
      : threads_(threads) {
    const PyPlan plan = PlanArg(plan_arg);
    SynthSetupOptions options;
    ApplyTuning(tuning, &options);
    options.synth.mode = SynthModeFromString(mode);
    options.background = OptionalPath(background).string();
    options.database = OptionalPath(database);
    options.actor = OptionalPath(actor);
    py::gil_scoped_release release;
    options.synth.Check();
    ThreadLimit limit(threads_);
    setup_ = std::make_unique<const SynthSetup>(
        options, ResolveSynthPlan(plan.plan, plan.file, options.database));
  }

  int num_frames() const { return setup_->num_frames(); }
  int width() const { return setup_->query().width; }
  int height() const { return setup_->query().height; }
  std::string mode() const { return ToString(setup_->options().mode); }
  py::object options() const { return ToPython(setup_->options().ToJson()); }

  // Frames `frames` (None = all) as an N x H x W x 4 uint8 RGBA array, frames[k] at index k.
  py::array_t<uint8_t> Frames(const py::object& frames_arg) const {
    std::vector<int> frames;
    if (frames_arg.is_none()) {
      for (int t = 0; t < num_frames(); ++t) frames.push_back(t);
    } else {
      for (py::handle t : frames_arg) frames.push_back(t.cast<int>());
    }
    setup_->CheckFrames(frames);
    const py::ssize_t h = height(), w = width();
    py::array_t<uint8_t> out({static_cast<py::ssize_t>(frames.size()), h, w, py::ssize_t{4}});
    uint8_t* data = out.mutable_data();
    {
      py::gil_scoped_release release;
      ThreadLimit limit(threads_);
      setup_->SynthesizeFrames(frames, [&](int64_t k, FrameSynthResult&& r) {
        BgraToRgba(ComposeBgra(r), data + k * h * w * 4);
      });
    }
    return out;
  }

  // Target frame t as an H x W x 4 uint8 RGBA array.
  py::array_t<uint8_t> Frame(int t) const {
    py::array_t<uint8_t> frames = Frames(py::make_tuple(t));
    return frames[py::int_(0)].cast<py::array_t<uint8_t>>();
  }

 private:
  int threads_ = 0;
  std::unique_ptr<const SynthSetup> setup_;
};

// vbc.synthesize: one frame (an int) as H x W x 4, or several (any iterable of ints, None = all)
// as N x H x W x 4.
py::array_t<uint8_t> Synthesize(const py::object& plan, const py::object& frames,
                                const std::string& mode, const py::object& background,
                                const py::object& database, const py::object& actor, int threads,
                                const py::object& tuning) {
  const PySynthesizer synthesizer(plan, mode, background, database, actor, threads, tuning);
  if (py::isinstance<py::int_>(frames)) return synthesizer.Frame(frames.cast<int>());
  return synthesizer.Frames(frames);
}

constexpr const char* kArgsDoc =
    "`plan`: a vbc.Plan or the path of plan.json. `mode`: 'full', 'static' or 'best-frame'. "
    "`background`: "
    "an image of the target size, a folder of frame_XXXXXX.png (e.g. a ground truth's backdrop/), "
    "or "
    "'#rrggbb' (default: the database's backdrop colour). `database`, `actor`: override the plan's "
    "database and DB/actor.glb. `threads`: 0 = all cores. `options`: the tuning options as "
    "`vbc synth --options` takes them, a dict shaped like summary.json's 'options' (whole or in "
    "part) or the path of such a file or of a summary.json. Frames are RGBA (the composite over the "
    "background, alpha = the actor), the pixels `vbc synth` writes for the same plan and options, "
    "for any frames asked.";

}  // namespace

void BindSynthesis(py::module_& m) {
  static const std::string class_doc =
      std::string("Synthesis from a plan (paper §6), loaded once for many frames. ") + kArgsDoc;
  static const std::string function_doc =
      std::string(
          "Synthesizes target frames of a plan without writing files: an int gives one frame, "
          "H x W x 4 uint8; an iterable of ints (or None = all) N x H x W x 4. ") +
      kArgsDoc;
  py::class_<PySynthesizer>(m, "Synthesizer", class_doc.c_str())
      .def(py::init<const py::object&, const std::string&, const py::object&, const py::object&,
                    const py::object&, int, const py::object&>(),
           py::arg("plan"), py::kw_only(), py::arg("mode") = "full",
           py::arg("background") = py::none(), py::arg("database") = py::none(),
           py::arg("actor") = py::none(), py::arg("threads") = 0, py::arg("options") = py::none())
      .def_property_readonly("num_frames", &PySynthesizer::num_frames)
      .def_property_readonly("width", &PySynthesizer::width)
      .def_property_readonly("height", &PySynthesizer::height)
      .def_property_readonly("mode", &PySynthesizer::mode)
      .def_property_readonly("options", &PySynthesizer::options,
                             "The effective synthesis options (summary.json's).")
      .def("frame", &PySynthesizer::Frame, py::arg("t"), "Target frame t: H x W x 4 uint8, RGBA.")
      .def("frames", &PySynthesizer::Frames, py::arg("frames") = py::none(),
           "Target frames (an iterable of ints, e.g. range(0, 10); None = all): N x H x W x 4 "
           "uint8, RGBA.");
  m.def("synthesize", &Synthesize, py::arg("plan"), py::arg("frames") = py::none(), py::kw_only(),
        py::arg("mode") = "full", py::arg("background") = py::none(),
        py::arg("database") = py::none(), py::arg("actor") = py::none(), py::arg("threads") = 0,
        py::arg("options") = py::none(), function_doc.c_str());
}

}  // namespace vbc::python
