// Per-view facet visibility and the visibility score V of the retrieval (Xu et al. 2011, §5):
// V(q, d) = number of mesh facets visible both in the query view and in the database frame-view,
// optionally restricted to a subset of facets (the face facets for the head source).
#pragma once

#include <bit>
#include <cstdint>
#include <vector>

#include "vbc/raster/rasterizer.h"

namespace vbc {

// One bit per mesh facet (face index), packed in 64-bit words; bits past num_facets stay zero.
struct FacetBitset {
  std::vector<uint64_t> words;
  int num_facets = 0;

  FacetBitset() = default;
  explicit FacetBitset(int num_facets) : words((num_facets + 63) / 64, 0), num_facets(num_facets) {}

  void Set(int facet) { words[facet >> 6] |= uint64_t{1} << (facet & 63); }
  void Reset(int facet) { words[facet >> 6] &= ~(uint64_t{1} << (facet & 63)); }
  bool Test(int facet) const { return (words[facet >> 6] >> (facet & 63)) & 1; }
  // Number of set bits.
  int Count() const;
  // Indices of the set bits, ascending.
  std::vector<int> ToList() const;
};

// Bitset of num_facets bits with the listed facets set (e.g. the face facets of the head).
// Throws InputError when a facet is out of range.
FacetBitset FacetBitsetFromList(int num_facets, const std::vector<int>& facets);

// popcount(a & b) over `num_words` words (the hot loop of retrieval; uses the POPCNT instruction
// when the CPU has it, chosen at load time).
int CountCommonWords(const uint64_t* a, const uint64_t* b, int num_words);
// popcount(a & b & mask) over `num_words` words.
int CountCommonWords(const uint64_t* a, const uint64_t* b, const uint64_t* mask, int num_words);

// popcount(a & b): facets set in both. Throws InputError when the sizes differ.
int CountCommon(const FacetBitset& a, const FacetBitset& b);
// popcount(a & b & mask): common facets restricted to `mask`.
int CountCommon(const FacetBitset& a, const FacetBitset& b, const FacetBitset& mask);

struct VisibilityOptions {
  // A facet is visible when it owns at least this many pixels of the face-id buffer; >= 1.
  int min_pixels = 1;

  // Throws InputError naming the field, the value and the broken rule.
  void Check() const;
};

// Facets visible in a rendered view: those owning >= min_pixels pixels of buffers.face_id.
// Throws InputError when a face id is >= num_facets.
void ComputeVisibleFacets(const VisibilityOptions& options, const RasterBuffers& buffers,
                          int num_facets, FacetBitset* visible);

}  // namespace vbc
