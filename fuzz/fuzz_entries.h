// What each libFuzzer harness (fuzz/*_fuzz.cc) feeds its input to, kept in a library so that the
// default build runs the inputs in fuzz/regressions/ through the same code (fuzz_regression_test).
//
// Every entry takes arbitrary bytes as the content of one input file and returns normally when
// the input was read or refused with an InputError (bad input is expected; naming it is what vbc
// promises). Anything else escaping (LogicError, std::bad_alloc, std::out_of_range, a JSON
// library's exception) is a finding: the entries let it through, and libFuzzer reports it with the
// input that caused it, as it does crashes and sanitizer reports.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vbc::fuzz {

using Entry = void (*)(const uint8_t* data, size_t size);

struct NamedEntry {
  const char* name;  // the harness: fuzz_<name>, corpus and regressions folder <name>
  Entry entry;
};

// A BVH motion file: the header and frame validation (motion/bvh_validate.h), then the import
// through Assimp (motion/motion_import.h) when the validation accepts it.
void Bvh(const uint8_t* data, size_t size);
// A binary glTF (.glb) actor (actor/actor_gltf.h).
void ActorGlb(const uint8_t* data, size_t size);
// A vbc cameras JSON (camera/calibration_io.h).
void CamerasJson(const uint8_t* data, size_t size);
// An EasyMocap intri.yml; the extri.yml is the same bytes' second half (the first byte says where
// the split is), so both files and their agreement are fuzzed.
void CamerasEasyMocap(const uint8_t* data, size_t size);
// A Qualisys .qca.txt calibration (camera/qualisys_io.h).
void CamerasQualisys(const uint8_t* data, size_t size);
// A query JSON (query/query.h).
void Query(const uint8_t* data, size_t size);
// A plan JSON (retrieval/plan_io.h): read, and every frame's fields the way synthesis reads them.
void Plan(const uint8_t* data, size_t size);
// The catalog's blobs (database/blobs.h): the input split into a joints, a centre, a pose and a
// visibility blob, each decoded.
void Blobs(const uint8_t* data, size_t size);

// All of the above, in the order scripts/fuzz runs them.
const std::vector<NamedEntry>& Entries();

}  // namespace vbc::fuzz
