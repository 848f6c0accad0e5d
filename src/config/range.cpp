#include "range.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace jamflow::config::detail {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

double parse_bound(const std::string& s, const std::string& whole) {
  std::size_t used = 0;
  const std::string t = trim(s);
  const double v = std::stod(t, &used);
  if (used != t.size()) throw std::invalid_argument("range: bad bound in '" + whole + "'");
  return v;
}

}  // namespace

Range::Range(std::string text)
    : text_(std::move(text)), lo_(-std::numeric_limits<double>::infinity()),
      hi_(std::numeric_limits<double>::infinity()) {
  std::string body = text_;
  if (starts_with(body, "nonzero, ")) {
    nonzero_ = true;
    body = body.substr(9);
  }
  if (starts_with(body, ">= ")) {
    lo_ = parse_bound(body.substr(3), text_);
  } else if (starts_with(body, "> ")) {
    lo_ = parse_bound(body.substr(2), text_);
    lo_open_ = true;
  } else if (starts_with(body, "<= ")) {
    hi_ = parse_bound(body.substr(3), text_);
  } else if (starts_with(body, "< ")) {
    hi_ = parse_bound(body.substr(2), text_);
    hi_open_ = true;
  } else {
    const auto comma = body.find(',');
    if (body.size() < 5 || comma == std::string::npos || (body.front() != '[' && body.front() != '(') ||
        (body.back() != ']' && body.back() != ')'))
      throw std::invalid_argument("range: cannot parse '" + text_ + "'");
    lo_open_ = body.front() == '(';
    hi_open_ = body.back() == ')';
    lo_ = parse_bound(body.substr(1, comma - 1), text_);
    hi_ = parse_bound(body.substr(comma + 1, body.size() - comma - 2), text_);
  }
}

bool Range::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (nonzero_ && x == 0.0) return false;
  const bool above_lo = lo_open_ ? x > lo_ : x >= lo_;
  const bool below_hi = hi_open_ ? x < hi_ : x <= hi_;
  return above_lo && below_hi;
}

}  // namespace jamflow::config::detail
