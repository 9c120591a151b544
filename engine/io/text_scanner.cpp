// Internal to engine/io: the text scanner shared by the line-based formats (see text_scanner.hpp).
#include "engine/io/text_scanner.hpp"

#include <cmath>
#include <system_error>

#include <fast_float/fast_float.h>

namespace lode::io::detail {

bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char ca = a[i];
    char cb = b[i];
    if (ca >= 'A' && ca <= 'Z') ca = static_cast<char>(ca - 'A' + 'a');
    if (cb >= 'A' && cb <= 'Z') cb = static_cast<char>(cb - 'A' + 'a');
    if (ca != cb) return false;
  }
  return true;
}

namespace {

// fast_float rejects a leading '+', which some exporters write; skip it unless a second sign
// follows ("+-1" stays malformed).
const char* skip_plus(const char* p, const char* end) noexcept {
  if (p != end && *p == '+' && p + 1 != end && p[1] != '-' && p[1] != '+') return p + 1;
  return p;
}

template <class T>
const char* parse_real(const char* p, const char* end, T& value) noexcept {
  p = skip_plus(p, end);
  auto result = fast_float::from_chars(p, end, value);
  if (result.ec != std::errc() || result.ptr == p) return nullptr;
  return result.ptr;
}

}  // namespace

const char* parse_double(const char* p, const char* end, double& value) noexcept {
  return parse_real(p, end, value);
}

const char* parse_float(const char* p, const char* end, float& value) noexcept {
  return parse_real(p, end, value);
}

// Hand-written because std::from_chars<int64_t> was a tenth of the time of reading a large OBJ.
const char* parse_int(const char* p, const char* end, int64_t& value) noexcept {
  bool negative = false;
  if (p != end && (*p == '-' || *p == '+')) {
    negative = *p == '-';
    ++p;
  }
  const char* digits = p;
  while (p != end && *p == '0') ++p;  // leading zeros do not count towards the 19-digit limit
  const char* significant = p;
  uint64_t magnitude = 0;
  while (p != end && static_cast<unsigned>(*p - '0') < 10) {
    magnitude = magnitude * 10 + static_cast<unsigned>(*p - '0');  // 19 digits fit in uint64
    ++p;
  }
  if (p == digits) return nullptr;
  const uint64_t limit = negative ? uint64_t{1} << 63 : (uint64_t{1} << 63) - 1;
  if (p - significant > 19 || magnitude > limit) return nullptr;
  value = negative ? static_cast<int64_t>(0 - magnitude) : static_cast<int64_t>(magnitude);
  return p;
}

TextScanner::TextScanner(std::string_view text, const std::string& name) noexcept
    : begin_(text.data()), p_(text.data()), end_(text.data() + text.size()), name_(name) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") p_ += 3;
}

void TextScanner::next_line() {
  while (p_ != end_ && !is_eol(*p_)) ++p_;
  if (p_ == end_) return;
  if (*p_ == '\r' && p_ + 1 != end_ && p_[1] == '\n') ++p_;
  ++p_;
  ++line_;
  if ((line_ & 0xFFFF) == 0) [[unlikely]] poll_cancel(name_, "line", line_);
}

bool TextScanner::rest_is_empty(char comment) noexcept {
  skip_blanks();
  return at_eol() || (comment != '\0' && *p_ == comment);
}

bool TextScanner::next_content_line(char comment) {
  while (p_ != end_) {
    if (!rest_is_empty(comment)) return true;
    next_line();
  }
  return false;
}

std::string_view TextScanner::word() noexcept {
  skip_blanks();
  const char* start = p_;
  while (p_ != end_ && !is_space(*p_)) ++p_;
  return {start, static_cast<std::size_t>(p_ - start)};
}

std::string_view TextScanner::token() {
  for (;;) {
    skip_blanks();
    if (p_ == end_ || !is_eol(*p_)) break;
    next_line();
  }
  return word();
}

std::string_view TextScanner::field(char stop) const noexcept {
  const char* q = p_;
  while (q != end_ && !is_space(*q) && !(stop != '\0' && *q == stop)) ++q;
  return {p_, static_cast<std::size_t>(q - p_)};
}

void TextScanner::bad_number(const char* what, char stop, bool finite) const {
  if (at_eol()) fail(std::string("missing ") + what);
  if (!finite) fail(std::string("non-finite ") + what + " " + quote(field(stop)));
  fail(std::string("malformed ") + what + " " + quote(field(stop)));
}

float TextScanner::number_f32(const char* what, char stop) {
  skip_blanks();
  float value = 0;
  const char* q = at_eol() ? nullptr : parse_float(p_, end_, value);
  if (q == nullptr || !at_delimiter(q, stop)) bad_number(what, stop, true);
  if (!std::isfinite(value)) fail(std::string("non-finite ") + what + " " + quote(field(stop)) + " (STL values are float32)");
  p_ = q;
  return value;
}

}  // namespace lode::io::detail
