#pragma once
// Allowed ranges of numeric scene keys, written once as text ("(0, 0.64]", ">= 0",
// "nonzero, [-1e6, 1e6]") and parsed, so that the check and the text of the error message
// (and of docs/scene-keys.md) cannot disagree.
#include <string>

namespace jamflow::config::detail {

class Range {
 public:
  /// Accepts "[a, b]", "(a, b]", "[a, b)", "(a, b)", ">= a", "> a", "<= b", "< b", each
  /// optionally prefixed by "nonzero, ". Throws std::invalid_argument on anything else.
  explicit Range(std::string text);

  /// False for NaN and infinities, and for values outside the range.
  bool contains(double x) const;
  const std::string& text() const { return text_; }

 private:
  std::string text_;
  double lo_;
  double hi_;
  bool lo_open_ = false;
  bool hi_open_ = false;
  bool nonzero_ = false;
};

}  // namespace jamflow::config::detail
