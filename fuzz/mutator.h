// A small, deterministic input mutator for the default build's fuzz smoke test
// (fuzz_smoke_test): the harnesses' entries (fuzz_entries.h) fed with random variations of their
// seed corpora, without libFuzzer's coverage guidance or sanitizers. It finds what a parser does
// with inputs near valid ones (a flipped digit, a cut line, a token from another file) in the CI
// run, where clang's libFuzzer build (scripts/fuzz) does not fit.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace vbc::fuzz {

class Mutator {
 public:
  // `corpus` must not be empty; its files are what mutants start from and splice in.
  Mutator(std::vector<std::string> corpus, uint64_t seed, size_t max_size);

  // The next mutant: a corpus file with 1 to 4 mutations stacked (bit flips, random or
  // boundary bytes, a number replaced by an extreme one, ranges deleted, repeated or spliced in
  // from another corpus file), at most max_size bytes.
  std::string Next();

 private:
  void MutateOnce(std::string* bytes);
  size_t Below(size_t n);  // uniform in [0, n), n > 0

  std::vector<std::string> corpus_;
  std::mt19937_64 random_;
  size_t max_size_;
};

}  // namespace vbc::fuzz
