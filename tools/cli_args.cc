#include "tools/cli_args.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "tools/cli_common.h"

namespace p25::tools {
namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// "an integer 0..31", "an integer >= 1", "a non-negative integer": the range as the user
// needs it, without the type's own limits.
std::string IntegerRange(bool is_signed, bool has_min, bool has_max, const std::string& min,
                         const std::string& max) {
  if (has_min && has_max) return "an integer " + min + ".." + max;
  if (has_min) return !is_signed && min == "0" ? "a non-negative integer" : "an integer >= " + min;
  if (has_max) return "an integer <= " + max;
  return "an integer";
}

}  // namespace

ArgReader::ArgReader(const char* tool, const std::vector<std::string>& args)
    : tool_(tool), args_(args) {}

bool ArgReader::Next() {
  if (failed() || next_ >= args_.size()) return false;
  cur_ = next_++;
  flag_ = args_[cur_];
  meaning_ = nullptr;
  return true;
}

std::string ArgReader::Expected(const std::string& expected) const {
  return meaning_ ? expected + " (" + meaning_ + ")" : expected;
}

bool ArgReader::HelpOrVersion(std::ostream& out, const char* help) const {
  if (Is("-h", "--help")) {
    out << help;
    return true;
  }
  if (Is("--version")) {
    out << kVersion << "\n";
    return true;
  }
  return false;
}

bool ArgReader::IsOption() const { return !arg().empty() && arg()[0] == '-'; }

bool ArgReader::TakeValue(const std::string& what) {
  if (next_ >= args_.size()) {
    error_ = std::string(tool_) + ": " + flag_ + " expects " + Expected(what) +
             ", but it is the last argument";
    return false;
  }
  value_ = args_[next_++];
  return true;
}

bool ArgReader::Reject(const std::string& expected) {
  error_ = std::string(tool_) + ": " + flag_ + " expects " + Expected(expected) + ", got '" +
           value_ + "'";
  return false;
}

bool ArgReader::Fail(const std::string& message) {
  error_ = std::string(tool_) + ": " + message;
  return false;
}

bool ArgReader::Value(std::string* out, const char* what) {
  if (!TakeValue(what)) return false;
  *out = value_;
  return true;
}

bool ArgReader::Append(std::vector<std::string>* out, const char* what) {
  if (!TakeValue(what)) return false;
  out->push_back(value_);
  return true;
}

bool ArgReader::Choice(std::string* out, std::initializer_list<const char*> choices) {
  std::string expected;
  size_t k = 0;
  for (const char* c : choices) {
    expected += k == 0 ? "" : k + 1 == choices.size() ? " or " : ", ";
    expected += c;
    ++k;
  }
  if (!TakeValue(expected)) return false;
  for (const char* c : choices) {
    if (value_ == c) {
      *out = value_;
      return true;
    }
  }
  return Reject(expected);
}

bool ArgReader::ParseUint64(const std::string& s, uint64_t* out) {
  if (s.empty()) return false;
  uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    const uint64_t d = static_cast<uint64_t>(c - '0');
    if (v > (UINT64_MAX - d) / 10) return false;
    v = v * 10 + d;
  }
  *out = v;
  return true;
}

bool ArgReader::ParseInt64(const std::string& s, int64_t* out) {
  const bool negative = !s.empty() && s[0] == '-';
  const bool sign = negative || (!s.empty() && s[0] == '+');
  uint64_t magnitude = 0;
  if (!ParseUint64(s.substr(sign ? 1 : 0), &magnitude)) return false;
  // INT64_MIN's magnitude is one more than INT64_MAX's.
  const uint64_t limit = static_cast<uint64_t>(INT64_MAX) + (negative ? 1 : 0);
  if (magnitude > limit) return false;
  *out = negative ? static_cast<int64_t>(0 - magnitude) : static_cast<int64_t>(magnitude);
  return true;
}

bool ArgReader::ParseDouble(const std::string& s, double* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool ArgReader::SignedValue(int64_t* out, int64_t min, int64_t max, int64_t type_min,
                            int64_t type_max) {
  const std::string expected = IntegerRange(true, min != type_min, max != type_max,
                                            std::to_string(min), std::to_string(max));
  if (!TakeValue(expected)) return false;
  int64_t v = 0;
  if (!ParseInt64(value_, &v) || v < min || v > max) return Reject(expected);
  *out = v;
  return true;
}

bool ArgReader::UnsignedValue(uint64_t* out, uint64_t min, uint64_t max, uint64_t type_max) {
  const std::string expected =
      IntegerRange(false, true, max != type_max, std::to_string(min), std::to_string(max));
  if (!TakeValue(expected)) return false;
  uint64_t v = 0;
  if (!ParseUint64(value_, &v) || v < min || v > max) return Reject(expected);
  *out = v;
  return true;
}

bool ArgReader::Double(double* out, double min, double max) {
  std::string expected = "a number";
  if (std::isfinite(min) && std::isfinite(max)) {
    expected += " " + Number(min) + ".." + Number(max);
  } else if (std::isfinite(min)) {
    expected += " >= " + Number(min);
  } else if (std::isfinite(max)) {
    expected += " <= " + Number(max);
  }
  if (!TakeValue(expected)) return false;
  double v = 0;
  if (!ParseDouble(value_, &v) || v < min || v > max) return Reject(expected);
  *out = v;
  return true;
}

bool ArgReader::PositiveDouble(double* out, double max) {
  const std::string expected =
      std::isfinite(max) ? "a positive number <= " + Number(max) : "a positive number";
  if (!TakeValue(expected)) return false;
  double v = 0;
  if (!ParseDouble(value_, &v) || !(v > 0) || v > max) return Reject(expected);
  *out = v;
  return true;
}

bool ArgReader::Size(int* width, int* height, int min, int max) {
  const std::string expected =
      "WxH with W and H in " + std::to_string(min) + ".." + std::to_string(max);
  if (!TakeValue(expected)) return false;
  const size_t x = value_.find('x');
  int64_t w = 0, h = 0;
  if (x == std::string::npos || !ParseInt64(value_.substr(0, x), &w) ||
      !ParseInt64(value_.substr(x + 1), &h) || w < min || w > max || h < min || h > max) {
    return Reject(expected);
  }
  *width = static_cast<int>(w);
  *height = static_cast<int>(h);
  return true;
}

bool ArgReader::Positional(std::string* out) {
  if (IsOption()) return Unknown();
  if (!out->empty()) return Fail("more than one input ('" + *out + "' and '" + arg() + "')");
  *out = arg();
  return true;
}

bool ArgReader::Positionals(std::vector<std::string>* out) {
  if (IsOption()) return Unknown();
  out->push_back(arg());
  return true;
}

bool ArgReader::Unknown() {
  return Fail((IsOption() ? "unknown option '" : "unexpected argument '") + arg() + "'");
}

int ArgReader::Usage(std::ostream& err, const char* usage) const {
  if (failed()) err << error_ << "\n";
  err << usage;
  return kExitUsage;
}

Progress::Progress(const char* tool, bool on, std::ostream& err)
    : Progress(tool, on, err, ::isatty(2) == 1) {}

Progress::Progress(const char* tool, bool on, std::ostream& err, bool tty)
    : tool_(tool), on_(on), tty_(tty), err_(err) {}

void Progress::Step(const std::string& what) {
  if (!on_ || !tty_) return;
  const std::string line = std::string(tool_) + ": " + what;
  // Pad over the end of a longer previous line.
  err_ << "\r" << line << std::string(shown_ > line.size() ? shown_ - line.size() : 0, ' ')
       << std::flush;
  shown_ = std::max(shown_, line.size());
}

void Progress::Log(int64_t n, int64_t every, const std::string& what) {
  if (!on_) return;
  if (tty_) return Step(what);
  if (every > 0 && n % every == 0) err_ << tool_ << ": " << what << "\n" << std::flush;
}

void Progress::Done() {
  if (shown_ == 0) return;
  err_ << "\r" << std::string(shown_, ' ') << "\r" << std::flush;
  shown_ = 0;
}

}  // namespace p25::tools
