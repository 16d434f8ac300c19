// SynthOptions from JSON, the inverse of SynthOptions::ToJson: `vbc synth --options FILE.json`
// takes every tuning knob from such a file (docs/formats.md, "Synthesis options").
#pragma once

#include <filesystem>
#include <string>

#include "vbc/synthesis/synth_options.h"

namespace vbc {

// `base` with the keys of `json` (an object shaped like SynthOptions::ToJson, whole or in part)
// replacing its fields; then Check()ed. InputError names `source`, the key path
// ("warp.mls.alpha") and what was wrong; unknown keys are errors. mode is not read (the command
// line's).
SynthOptions SynthOptionsFromJson(const Json& json, const std::string& source, SynthOptions base = {});

// Which of the scene's estimated properties an options object gives (synthesis then uses them
// instead of what it would take from the database).
struct SceneOptionsGiven {
  bool light_dir = false;         // scene.light_dir (with scene.floor_y)
  bool background_color = false;  // scene.background_color
};
SceneOptionsGiven SceneGivenBy(const Json& json);

// The options object of `path`: an options file, or a vbc synth summary.json (its "options", so
// that a result's effective options can be given back).
Json ReadSynthOptionsJson(const std::filesystem::path& path);

}  // namespace vbc
