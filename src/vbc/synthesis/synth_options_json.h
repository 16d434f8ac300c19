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

// The options object of `path`: an options file, or a vbc synth summary.json (its "options", so
// that a result's effective options can be given back).
Json ReadSynthOptionsJson(const std::filesystem::path& path);

}  // namespace vbc
