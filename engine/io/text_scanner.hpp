// Internal to engine/io: a forward-only scanner over text held in memory, for the line-based
// formats (OBJ, OFF, ASCII PLY, ASCII STL, CSV, GOCAD, DXF, Surpac, GMT). It tracks the line
// number so that every error can name "file:line", parses numbers with fast_float (several times
// faster than strtod and locale-independent), and never reads past the end of the buffer.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "engine/io/io_detail.hpp"

namespace lode::io::detail {

inline bool is_blank(char c) noexcept { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }
inline bool is_eol(char c) noexcept { return c == '\n' || c == '\r'; }
inline bool is_space(char c) noexcept { return is_blank(c) || is_eol(c); }

/// ASCII case-insensitive equality (format keywords such as STL's "solid" appear in either case).
bool iequals(std::string_view a, std::string_view b) noexcept;

/// Parses a double at [p, end) with fast_float, accepting a leading '+' (fast_float does not).
/// Returns the end of the number, or nullptr when there is no number there. Does not check what
/// follows, nor whether the value is finite.
const char* parse_double(const char* p, const char* end, double& value) noexcept;
/// The same for float32 (STL stores float32 even in ASCII, so round trips stay float-exact).
const char* parse_float(const char* p, const char* end, float& value) noexcept;
/// Parses a decimal integer (optional sign). nullptr when there is none or it overflows int64.
const char* parse_int(const char* p, const char* end, int64_t& value) noexcept;

class TextScanner {
 public:
  /// Skips a UTF-8 byte-order mark: spreadsheet exports often start with one.
  TextScanner(std::string_view text, const std::string& name) noexcept;

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  /// 1-based number of the line holding the current position.
  [[nodiscard]] std::size_t line() const noexcept { return line_; }
  /// Byte offset of the current position from the start of the text.
  [[nodiscard]] std::size_t offset() const noexcept { return static_cast<std::size_t>(p_ - begin_); }
  [[nodiscard]] std::size_t remaining() const noexcept { return static_cast<std::size_t>(end_ - p_); }
  [[nodiscard]] bool at_end() const noexcept { return p_ == end_; }
  /// True at a line break or at the end of the text.
  [[nodiscard]] bool at_eol() const noexcept { return p_ == end_ || is_eol(*p_); }
  /// The current character; only valid when !at_end().
  [[nodiscard]] char peek() const noexcept { return *p_; }
  void advance() noexcept { ++p_; }

  void skip_blanks() noexcept {
    while (p_ != end_ && is_blank(*p_)) ++p_;
  }
  /// Moves past the rest of this line and its line break (\n, \r\n or a lone \r).
  /// Polls the read's cancel flag every 65,536 lines (ReadOptions::cancel): may throw Cancelled.
  void next_line();
  /// Skips blanks; true when the line has nothing more, or only a comment starting with
  /// `comment` (pass '\0' for formats without comments).
  [[nodiscard]] bool rest_is_empty(char comment) noexcept;
  /// Moves to the start of the next line with content: skips blank lines and lines whose first
  /// non-blank character is `comment`. Leaves the position at that first character. False at end.
  bool next_content_line(char comment);

  /// The next run of characters up to a blank or line break, after skipping blanks on this line.
  /// Empty at the end of the line.
  std::string_view word() noexcept;
  /// The next word, crossing line breaks (for token-based formats: ASCII PLY and STL).
  /// Empty only at the end of the text.
  std::string_view token();

  /// Reads a number after optional blanks on this line; it must end at a blank, a line break,
  /// `stop` or the end of the text. Throws InvalidInput naming the line (and `what`) when there
  /// is no number, it is malformed, or it is not finite.
  double number(const char* what, char stop = '\0') {
    skip_blanks();
    double value = 0;
    const char* q = at_eol() ? nullptr : parse_double(p_, end_, value);
    if (q == nullptr || !at_delimiter(q, stop) || !std::isfinite(value)) [[unlikely]] {
      bad_number(what, stop, q == nullptr || std::isfinite(value));
    }
    p_ = q;
    return value;
  }
  float number_f32(const char* what, char stop = '\0');
  /// Reads an integer after optional blanks on this line, ending like number().
  int64_t integer(const char* what, char stop = '\0') {
    skip_blanks();
    int64_t value = 0;
    const char* q = at_eol() ? nullptr : parse_int(p_, end_, value);
    if (q == nullptr || !at_delimiter(q, stop)) [[unlikely]] bad_number(what, stop, true);
    p_ = q;
    return value;
  }

  /// The text from the current position to the next blank, line break or `stop` (not consumed).
  [[nodiscard]] std::string_view field(char stop) const noexcept;

  [[noreturn]] void fail(const std::string& what) const { fail_line(name_, line_, what); }

 private:
  // The error for a number() or integer() that failed here; `finite` false for inf/nan.
  [[noreturn]] void bad_number(const char* what, char stop, bool finite) const;
  [[nodiscard]] bool at_delimiter(const char* q, char stop) const noexcept {
    return q == end_ || is_space(*q) || (stop != '\0' && *q == stop);
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  const std::string& name_;
  std::size_t line_ = 1;
};

}  // namespace lode::io::detail
