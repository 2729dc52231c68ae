// The argument reader and the progress meter every p25 command-line tool shares, so that each
// tool's flag loop is a table of one-line entries and every usage error is worded in one place:
//
//   ArgReader a("p25enc", args);
//   while (a.Next()) {
//     if (a.HelpOrVersion(out, kHelp)) return kExitOk;
//     else if (a.Is("-i")) a.Value(&input);
//     else if (a.Is("-qp")) a.Int(&qp, 0, 31);
//     else a.Unknown();
//   }
//   if (a.failed()) return a.Usage(err, kUsage);  // "p25enc: -qp expects an integer 0..31, got
//   'x'"
//
// Syntax (the same for every tool): a flag and its value are separate arguments (`-qp 12`, no
// `--flag=value`); a value is taken as it is, even when it starts with '-'; a repeated flag
// overwrites (Append collects); an argument starting with '-' that no entry claims is an unknown
// option; the reader stops at the first error. Nothing here touches the file system.
//
// Safe for untrusted arguments: no exceptions, no allocation beyond copies of the arguments,
// numeric overflow is a usage error. Not thread-safe (one reader per loop).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

namespace p25::tools {

class ArgReader {
 public:
  // `tool` prefixes every message ("p25enc"); `args` excludes the program name. Both must
  // outlive the reader.
  ArgReader(const char* tool, const std::vector<std::string>& args);

  // Moves to the next argument. False at the end and after any error, so `while (a.Next())`
  // stops at the first one.
  bool Next();
  // The current argument (valid after Next() returned true).
  const std::string& arg() const { return args_[cur_]; }
  // Whether the current argument is `flag` (or its alias, e.g. Is("-h", "--help")).
  bool Is(const char* flag) const { return arg() == flag; }
  bool Is(const char* flag, const char* alias) const { return arg() == flag || arg() == alias; }
  // -h/--help and --version, the same in every tool: when the current argument is one of them,
  // writes `help` or kVersion (and a newline) to `out` and returns true (the tool exits 0).
  bool HelpOrVersion(std::ostream& out, const char* help) const;
  // Whether the current argument looks like an option (starts with '-', "-" included).
  bool IsOption() const;

  // What the next value means, added to its messages: a.Meaning("seconds").Double(&t) gives
  // "--time expects a number (seconds), got 'x'". Cleared by Next().
  ArgReader& Meaning(const char* meaning) {
    meaning_ = meaning;
    return *this;
  }

  // Value readers: each consumes the argument after the flag. On success they store it and
  // return true; otherwise `out` is left untouched, the error is recorded (error()) and they
  // return false. `what` describes the expected value in the message ("a file").
  bool Value(std::string* out, const char* what = "a value");
  bool Append(std::vector<std::string>* out, const char* what = "a value");
  // One of `choices` ("grid or gp3").
  bool Choice(std::string* out, std::initializer_list<const char*> choices);
  // A decimal integer in [min, max]: optional sign for signed T, digits only, no spaces, no
  // overflow. The message states the range ("an integer 0..31", "an integer >= 1", "a
  // non-negative integer").
  template <typename T>
  bool Int(T* out, typename std::common_type<T>::type min = std::numeric_limits<T>::min(),
           typename std::common_type<T>::type max = std::numeric_limits<T>::max()) {
    static_assert(std::is_integral<T>::value, "Int reads integers");
    if constexpr (std::is_signed<T>::value) {
      int64_t v = 0;
      if (!SignedValue(&v, min, max, std::numeric_limits<T>::min(), std::numeric_limits<T>::max()))
        return false;
      *out = static_cast<T>(v);
    } else {
      uint64_t v = 0;
      if (!UnsignedValue(&v, min, max, std::numeric_limits<T>::max())) return false;
      *out = static_cast<T>(v);
    }
    return true;
  }
  // A finite number (strtod syntax) in [min, max].
  bool Double(double* out, double min = -std::numeric_limits<double>::infinity(),
              double max = std::numeric_limits<double>::infinity());
  // A finite number in (0, max].
  bool PositiveDouble(double* out, double max = std::numeric_limits<double>::infinity());
  // WxH, both integers in [min, max] ("640x480").
  bool Size(int* width, int* height, int min, int max);

  // Positional arguments. Positional: the current argument into `out`; an option-like argument
  // is an unknown option, and a second one when `out` is set is "more than one input".
  // Positionals: appended (the tool checks the count).
  bool Positional(std::string* out);
  bool Positionals(std::vector<std::string>* out);
  // The current argument is nobody's: "unknown option '-x'" or "unexpected argument 'x'".
  bool Unknown();

  // For a value the tool checks itself after Value(): records "<flag> expects <expected>, got
  // '<value>'" for the value just read. Returns false.
  bool Reject(const std::string& expected);
  // Records "<tool>: <message>" (a usage error the tool words itself). Returns false.
  bool Fail(const std::string& message);

  bool failed() const { return !error_.empty(); }
  // The first error, "<tool>: ..." without a newline; empty when there is none.
  const std::string& error() const { return error_; }
  // Writes the error (if any) and `usage` to `err`; returns kExitUsage.
  int Usage(std::ostream& err, const char* usage) const;

  // The number syntaxes above, for tools that parse compound values (A:B) themselves.
  static bool ParseInt64(const std::string& s, int64_t* out);
  static bool ParseUint64(const std::string& s, uint64_t* out);
  static bool ParseDouble(const std::string& s, double* out);

 private:
  // "<expected> (<meaning>)".
  std::string Expected(const std::string& expected) const;
  // Takes the argument after the flag into `value_`; records the missing-value error.
  bool TakeValue(const std::string& what);
  bool SignedValue(int64_t* out, int64_t min, int64_t max, int64_t type_min, int64_t type_max);
  bool UnsignedValue(uint64_t* out, uint64_t min, uint64_t max, uint64_t type_max);

  const char* tool_;
  const std::vector<std::string>& args_;
  size_t cur_ = 0, next_ = 0;
  std::string flag_, value_, error_;
  const char* meaning_ = nullptr;
};

// The progress meter of the long-running tools (p25enc, p25capture): one line on `err` that
// rewrites itself, shown only when `on` (no -q, no --no-progress) and `tty` (stderr is a
// terminal). Log() also suits non-terminals: there it prints every `every`-th count as a line
// (p25capture: "frame 30/300"). Done() (or the destructor) clears the line.
class Progress {
 public:
  Progress(const char* tool, bool on, std::ostream& err);
  Progress(const char* tool, bool on, std::ostream& err, bool tty);
  ~Progress() { Done(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // "<tool>: <what>" as the meter line (terminals only).
  void Step(const std::string& what);
  // Step(what) on a terminal; elsewhere "<tool>: <what>" as a line when `n` is a multiple of
  // `every`.
  void Log(int64_t n, int64_t every, const std::string& what);
  void Done();

 private:
  const char* tool_;
  bool on_, tty_;
  std::ostream& err_;
  size_t shown_ = 0;  // length of the meter line on screen (0: none)
};

}  // namespace p25::tools
