// Errors. Two kinds, kept apart as STYLE.md asks:
//  - InputError: bad user input (a file, a flag, a frame). The message names the file, the place in
//    it and what was expected. Library code throws it and never aborts on user input.
//  - VBC_CHECK: internal invariants; failure throws LogicError with the expression and values.
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace vbc {

// Bad input from the user: a malformed file, an unknown name, a bad option value.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  // `source` is the file (or flag) at fault, `where` the place in it ("line 12", "camera 'c3'").
  InputError(const std::string& source, const std::string& where, const std::string& problem)
      : std::runtime_error(Compose(source, where, problem)), source_(source) {}

  const std::string& source() const { return source_; }

 private:
  static std::string Compose(const std::string& source, const std::string& where,
                             const std::string& problem) {
    std::string s = source;
    if (!where.empty()) s += (s.empty() ? "" : ": ") + where;
    return s.empty() ? problem : s + ": " + problem;
  }
  std::string source_;
};

// A broken internal invariant (a bug in vbc, not in the input).
class LogicError : public std::logic_error {
 public:
  explicit LogicError(const std::string& message) : std::logic_error(message) {}
};

}  // namespace vbc

// Throws vbc::InputError with a formatted message.
#define VBC_THROW_INPUT(...) throw ::vbc::InputError(fmt::format(__VA_ARGS__))

// Internal invariant; prints the failed expression and location.
#define VBC_CHECK(cond)                                                                  \
  do {                                                                                   \
    if (!(cond))                                                                         \
      throw ::vbc::LogicError(fmt::format("{}:{}: check failed: {}", __FILE__, __LINE__, \
                                          #cond));                                       \
  } while (0)

// Internal invariant on a comparison; prints both values.
#define VBC_CHECK_OP(a, op, b)                                                              \
  do {                                                                                      \
    const auto& vbc_a_ = (a);                                                               \
    const auto& vbc_b_ = (b);                                                               \
    if (!(vbc_a_ op vbc_b_))                                                                \
      throw ::vbc::LogicError(fmt::format("{}:{}: check failed: {} {} {} ({} vs {})",       \
                                          __FILE__, __LINE__, #a, #op, #b, vbc_a_, vbc_b_)); \
  } while (0)
#define VBC_CHECK_EQ(a, b) VBC_CHECK_OP(a, ==, b)
#define VBC_CHECK_LT(a, b) VBC_CHECK_OP(a, <, b)
#define VBC_CHECK_LE(a, b) VBC_CHECK_OP(a, <=, b)
#define VBC_CHECK_GE(a, b) VBC_CHECK_OP(a, >=, b)
