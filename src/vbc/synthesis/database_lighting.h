// The database's studio lighting for relighting (lighting.h): fitted on samples of the database's
// own images and tracked poses, cached under a key of what the fit depends on. Synthesis reads a
// database only: the cache is written where o.relight.cache_file says (`vbc synth`: beside the
// plan, or DB/lighting.json with --cache-lighting), and read from DB/lighting.json when that holds
// the same key, else from the cache file (whose key names the database too).
#pragma once

#include <vector>

#include "vbc/body/actor.h"
#include "vbc/database/catalog.h"
#include "vbc/synthesis/lighting.h"
#include "vbc/synthesis/mesh_view.h"
#include "vbc/synthesis/shadow_caster.h"
#include "vbc/synthesis/synth_options.h"
#include "vbc/util/json_io.h"

namespace vbc::synthesis {

// The database's lighting: from DB/lighting.json or o.relight.cache_file when one was fitted with
// the same key, else fitted now and written to o.relight.cache_file (atomically; skipped with a
// warning when it cannot be written; not at all when it is empty). `summary`: where it came from
// ("source": "cache" | "fitted", "file") and the fit's statistics. Uses o.relight, o.sources and
// o.scene.light_dir.
LightingModel DatabaseLighting(const Database& database, const Actor& actor, const ConnectedParts& connected,
                               const SynthOptions& o, const std::vector<uint8_t>& closed_faces,
                               const ShadowCaster& caster, Json* summary);

}  // namespace vbc::synthesis
