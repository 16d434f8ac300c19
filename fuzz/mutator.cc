#include "fuzz/mutator.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <stdexcept>

namespace vbc::fuzz {

namespace {

// Bytes that mean something to the parsers: structure of JSON, YAML, XML and BVH, and the
// edges of a byte's range.
constexpr std::array<char, 18> kBoundaryBytes = {'\0', '\xff', '\x7f', '\x80', '\n', ' ', '"', '{', '}',
                                                 '[', ']', ',', ':', '-', '.', 'e', '<', '\t'};

// Numbers a field's check must refuse or survive.
const std::array<const char*, 14> kExtremeNumbers = {
    "0", "-1", "1e308", "-1e308", "nan", "inf", "4294967296", "99999999999999999999", "2147483648",
    "-0", "1e-320", "65536", "1e6", "-2147483649"};

bool IsNumberByte(char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == 'e' || c == '+'; }

}  // namespace

Mutator::Mutator(std::vector<std::string> corpus, uint64_t seed, size_t max_size)
    : corpus_(std::move(corpus)), random_(seed), max_size_(max_size) {
  if (corpus_.empty()) throw std::invalid_argument("Mutator: empty corpus");
}

size_t Mutator::Below(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(random_); }

std::string Mutator::Next() {
  std::string bytes = corpus_[Below(corpus_.size())];
  const size_t count = 1 + Below(4);
  for (size_t i = 0; i < count; ++i) MutateOnce(&bytes);
  if (bytes.size() > max_size_) bytes.resize(max_size_);
  return bytes;
}

void Mutator::MutateOnce(std::string* bytes) {
  std::string& b = *bytes;
  const size_t kind = Below(8);
  if (b.empty() && kind != 6) {  // only a splice grows an empty input
    b.push_back(kBoundaryBytes[Below(kBoundaryBytes.size())]);
    return;
  }
  const size_t at = b.empty() ? 0 : Below(b.size());
  switch (kind) {
    case 0:  // flip a bit
      b[at] = static_cast<char>(b[at] ^ (1 << Below(8)));
      break;
    case 1:  // a random byte
      b[at] = static_cast<char>(Below(256));
      break;
    case 2:  // a byte that means something
      b[at] = kBoundaryBytes[Below(kBoundaryBytes.size())];
      break;
    case 3: {  // the number around `at` (or one inserted there) replaced by an extreme one
      size_t begin = at, end = at;
      while (begin > 0 && IsNumberByte(b[begin - 1])) --begin;
      while (end < b.size() && IsNumberByte(b[end])) ++end;
      b.replace(begin, end - begin, kExtremeNumbers[Below(kExtremeNumbers.size())]);
      break;
    }
    case 4: {  // a range deleted
      const size_t n = 1 + Below(std::min<size_t>(b.size() - at, std::max<size_t>(16, b.size() / 8)));
      b.erase(at, n);
      break;
    }
    case 5: {  // a range repeated
      const size_t n = 1 + Below(std::min<size_t>(b.size() - at, 64));
      b.insert(at, b.substr(at, n));
      break;
    }
    case 6: {  // a range of another corpus file spliced in
      const std::string& other = corpus_[Below(corpus_.size())];
      if (other.empty()) break;
      const size_t from = Below(other.size());
      const size_t n = 1 + Below(std::min<size_t>(other.size() - from, 256));
      b.insert(at, other, from, n);
      break;
    }
    default:  // truncated
      b.resize(at);
      break;
  }
}

}  // namespace vbc::fuzz
