#include "vbc/raster/visibility.h"

#include <bit>

#include "vbc/util/exception.h"

namespace vbc {

int FacetBitset::Count() const {
  int count = 0;
  for (uint64_t w : words) count += std::popcount(w);
  return count;
}

std::vector<int> FacetBitset::ToList() const {
  std::vector<int> list;
  for (size_t w = 0; w < words.size(); ++w) {
    for (uint64_t bits = words[w]; bits != 0; bits &= bits - 1) {
      list.push_back(static_cast<int>(64 * w) + std::countr_zero(bits));
    }
  }
  return list;
}

FacetBitset FacetBitsetFromList(int num_facets, const std::vector<int>& facets) {
  FacetBitset set(num_facets);
  for (int f : facets) {
    if (f < 0 || f >= num_facets)
      VBC_THROW_INPUT("FacetBitsetFromList: facet {} is out of range [0, {})", f, num_facets);
    set.Set(f);
  }
  return set;
}

namespace {
void CheckSameSize(const FacetBitset& a, const FacetBitset& b) {
  if (a.num_facets != b.num_facets || a.words.size() != b.words.size())
    VBC_THROW_INPUT("CountCommon: facet sets of {} and {} facets (same mesh expected)",
                    a.num_facets, b.num_facets);
}
}  // namespace

// A popcnt clone and a portable one, chosen at load time by an ifunc resolver. ThreadSanitizer's
// instrumented resolver runs before its runtime is up and crashes every binary at start, so that
// build keeps the portable one.
#if defined(__SANITIZE_THREAD__)
#define VBC_POPCNT_CLONES
#else
#define VBC_POPCNT_CLONES __attribute__((target_clones("popcnt", "default")))
#endif

VBC_POPCNT_CLONES int CountCommonWords(const uint64_t* a, const uint64_t* b, int num_words) {
  int count = 0;
  for (int w = 0; w < num_words; ++w) count += std::popcount(a[w] & b[w]);
  return count;
}

VBC_POPCNT_CLONES int CountCommonWords(const uint64_t* a, const uint64_t* b, const uint64_t* mask,
                                         int num_words) {
  int count = 0;
  for (int w = 0; w < num_words; ++w) count += std::popcount(a[w] & b[w] & mask[w]);
  return count;
}

int CountCommon(const FacetBitset& a, const FacetBitset& b) {
  CheckSameSize(a, b);
  return CountCommonWords(a.words.data(), b.words.data(), static_cast<int>(a.words.size()));
}

int CountCommon(const FacetBitset& a, const FacetBitset& b, const FacetBitset& mask) {
  CheckSameSize(a, b);
  CheckSameSize(a, mask);
  return CountCommonWords(a.words.data(), b.words.data(), mask.words.data(),
                          static_cast<int>(a.words.size()));
}

void VisibilityOptions::Check() const {
  if (min_pixels < 1)
    VBC_THROW_INPUT("VisibilityOptions::min_pixels = {} must be >= 1", min_pixels);
}

void ComputeVisibleFacets(const VisibilityOptions& options, const RasterBuffers& buffers,
                          int num_facets, FacetBitset* visible) {
  options.Check();
  *visible = FacetBitset(num_facets);
  const auto check_face = [num_facets](int32_t f) {
    if (f >= num_facets)
      VBC_THROW_INPUT("ComputeVisibleFacets: face id {} in the buffers for a mesh of {} facets", f,
                      num_facets);
  };
  if (options.min_pixels == 1) {
    // Any owned pixel makes the facet visible.
    for (int32_t f : buffers.face_id) {
      if (f < 0) continue;
      check_face(f);
      visible->Set(f);
    }
    return;
  }
  // Count pixels per facet, then threshold.
  std::vector<int> pixels(num_facets, 0);
  for (int32_t f : buffers.face_id) {
    if (f < 0) continue;
    check_face(f);
    ++pixels[f];
  }
  for (int f = 0; f < num_facets; ++f) {
    if (pixels[f] >= options.min_pixels) visible->Set(f);
  }
}

}  // namespace vbc
