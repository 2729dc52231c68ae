#include "bba/bvh_reader.h"

#include <charconv>
#include <cmath>
#include <string_view>
#include <vector>

#include "base/file_io.h"

namespace p25::bba {
namespace {

inline bool IsSpace(uint8_t c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' ||
                                        c == '\f' || c == '\v'; }
inline bool IsLineSpace(uint8_t c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' ||
                                            c == '\v'; }

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

// Printable excerpt of a token for messages (bounded, control bytes escaped).
std::string Quote(std::string_view t) {
  std::string out = "'";
  for (size_t i = 0; i < t.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(t[i]);
    if (c >= 32 && c < 127) {
      out += static_cast<char>(c);
    } else {
      static const char* kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (t.size() > 40) out += "...";
  return out + "'";
}

// Parses a whole token as a finite double. Returns false with *why set when it is not one.
bool ParseNumber(std::string_view t, double* out, const char** why) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (b < e && *b == '+') ++b;
  double v = 0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec == std::errc::result_out_of_range) {
    *why = "is out of range";
    return false;
  }
  if (r.ec != std::errc() || r.ptr != e || b == e) {
    *why = "is not a number";
    return false;
  }
  if (!std::isfinite(v)) {
    *why = "is not finite (NaN and infinities are refused)";
    return false;
  }
  *out = v;
  return true;
}

class Parser {
 public:
  Parser(const uint8_t* data, size_t size, const std::string& path, const DecodeLimits& limits)
      : data_(data), size_(size), path_(path), limits_(limits) {
    if (size_ >= 3 && data_[0] == 0xEF && data_[1] == 0xBB && data_[2] == 0xBF) pos_ = 3;
  }

  StatusOr<Motion> Run() {
    P25_RETURN_IF_ERROR(CheckLimit(size_, limits_.max_input_bytes, path_ + ": input bytes"));
    std::string_view tok;
    if (!NextToken(&tok)) return Truncated("empty file, expected HIERARCHY");
    if (!EqualsIgnoreCase(tok, "HIERARCHY")) {
      return Corrupt("expected HIERARCHY, found " + Quote(tok));
    }
    bool any_root = false;
    for (;;) {
      if (!NextToken(&tok)) return Truncated("file ends before MOTION");
      if (EqualsIgnoreCase(tok, "ROOT")) {
        P25_RETURN_IF_ERROR(ParseHierarchy());
        any_root = true;
      } else if (EqualsIgnoreCase(tok, "MOTION")) {
        break;
      } else {
        return Corrupt("expected ROOT or MOTION, found " + Quote(tok));
      }
    }
    if (!any_root) return Corrupt("MOTION before any ROOT");
    P25_RETURN_IF_ERROR(ParseMotion());
    return std::move(motion_);
  }

 private:
  struct Block {
    int joint;        // joint index
    bool end_site;    // an End Site block of `joint`
    bool has_offset;
    bool has_channels;
  };

  Status Corrupt(const std::string& what) const {
    return CorruptDataError(path_ + ":" + std::to_string(line_) + ": " + what);
  }
  Status Truncated(const std::string& what) const {
    return TruncatedError(path_ + ":" + std::to_string(line_) + ": " + what);
  }

  // Skips whitespace (counting lines) and returns the next run of non-space bytes.
  bool NextToken(std::string_view* out) {
    while (pos_ < size_ && IsSpace(data_[pos_])) {
      if (data_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= size_) return false;
    const size_t start = pos_;
    while (pos_ < size_ && !IsSpace(data_[pos_])) ++pos_;
    *out = std::string_view(reinterpret_cast<const char*>(data_ + start), pos_ - start);
    return true;
  }

  // The rest of the current line, trimmed (the newline is not consumed).
  std::string_view RestOfLine() {
    while (pos_ < size_ && IsLineSpace(data_[pos_])) ++pos_;
    const size_t start = pos_;
    while (pos_ < size_ && data_[pos_] != '\n') ++pos_;
    size_t end = pos_;
    while (end > start && IsSpace(data_[end - 1])) --end;
    return std::string_view(reinterpret_cast<const char*>(data_ + start), end - start);
  }

  Status ReadNumberToken(const char* what, double* out) {
    std::string_view tok;
    if (!NextToken(&tok)) return Truncated(std::string("file ends in ") + what);
    const char* why = "";
    if (!ParseNumber(tok, out, &why)) {
      return Corrupt(std::string(what) + ": " + Quote(tok) + " " + why);
    }
    return Status::Ok();
  }

  std::string JointLabel(int j) const { return "'" + motion_.skeleton.joints[j].name + "'"; }

  // Called after the ROOT keyword: parses that root's whole subtree with an explicit stack.
  Status ParseHierarchy() {
    std::vector<Block> stack;
    P25_RETURN_IF_ERROR(OpenJoint(-1, "ROOT", &stack));
    std::string_view tok;
    while (!stack.empty()) {
      if (!NextToken(&tok)) {
        return Truncated("file ends inside joint " + JointLabel(stack.back().joint));
      }
      Block& top = stack.back();
      Joint& joint = motion_.skeleton.joints[top.joint];
      if (tok == "}") {
        if (!top.has_offset) {
          return Corrupt(std::string(top.end_site ? "End Site of joint " : "joint ") +
                         JointLabel(top.joint) + " has no OFFSET");
        }
        stack.pop_back();
      } else if (EqualsIgnoreCase(tok, "OFFSET")) {
        if (top.has_offset) return Corrupt("second OFFSET in joint " + JointLabel(top.joint));
        Vec3 v;
        for (int a = 0; a < 3; ++a) P25_RETURN_IF_ERROR(ReadNumberToken("OFFSET", &v[a]));
        top.has_offset = true;
        if (top.end_site) {
          joint.end_sites.push_back(v);
        } else {
          joint.offset = v;
        }
      } else if (EqualsIgnoreCase(tok, "CHANNELS")) {
        if (top.end_site) return Corrupt("CHANNELS inside an End Site");
        if (top.has_channels) return Corrupt("second CHANNELS in joint " + JointLabel(top.joint));
        top.has_channels = true;
        double n;
        P25_RETURN_IF_ERROR(ReadNumberToken("CHANNELS count", &n));
        if (n < 0 || n > 64 || n != std::floor(n)) {
          return Corrupt("joint " + JointLabel(top.joint) + " declares " + std::to_string(n) +
                         " channels (0 to 64 accepted)");
        }
        const int count = static_cast<int>(n);
        for (int c = 0; c < count; ++c) {
          if (!NextToken(&tok)) return Truncated("file ends in CHANNELS");
          ChannelType ch;
          if (!ParseChannelName(std::string(tok), &ch)) {
            return Corrupt("joint " + JointLabel(top.joint) + " declares " +
                           std::to_string(count) + " channels; " + Quote(tok) +
                           " is not a channel name");
          }
          joint.channels.push_back(ch);
        }
        total_channels_ += static_cast<uint64_t>(count);
      } else if (EqualsIgnoreCase(tok, "JOINT")) {
        if (top.end_site) return Corrupt("JOINT inside an End Site");
        P25_RETURN_IF_ERROR(OpenJoint(top.joint, "JOINT", &stack));
      } else if (EqualsIgnoreCase(tok, "End")) {
        if (top.end_site) return Corrupt("End Site inside an End Site");
        const std::string_view rest = RestOfLine();
        bool brace = false;
        std::string_view word = rest;
        if (!word.empty() && word.back() == '{') {
          brace = true;
          word.remove_suffix(1);
          while (!word.empty() && IsSpace(static_cast<uint8_t>(word.back()))) word.remove_suffix(1);
        }
        if (!EqualsIgnoreCase(word.substr(0, 4), "Site")) {
          return Corrupt("expected 'End Site', found 'End " + std::string(rest.substr(0, 40)) +
                         "'");
        }
        if (stack.size() >= limits_.max_depth) {
          return ResourceLimitError(path_ + ":" + std::to_string(line_) +
                                    ": hierarchy nesting exceeds the limit " +
                                    std::to_string(limits_.max_depth));
        }
        const int jidx = top.joint;
        if (!brace) P25_RETURN_IF_ERROR(ExpectOpenBrace("End Site"));
        stack.push_back({jidx, true, false, true});
      } else if (EqualsIgnoreCase(tok, "ROOT")) {
        return Corrupt("ROOT inside joint " + JointLabel(top.joint) + " (missing '}')");
      } else if (EqualsIgnoreCase(tok, "MOTION")) {
        return Corrupt("MOTION inside joint " + JointLabel(top.joint) + " (missing '}')");
      } else {
        return Corrupt("unknown keyword " + Quote(tok) + " in joint " + JointLabel(top.joint));
      }
    }
    return Status::Ok();
  }

  Status ExpectOpenBrace(const std::string& what) {
    std::string_view tok;
    if (!NextToken(&tok)) return Truncated("file ends after " + what + ", expected '{'");
    if (tok != "{") return Corrupt("expected '{' after " + what + ", found " + Quote(tok));
    return Status::Ok();
  }

  Status OpenJoint(int parent, const char* keyword, std::vector<Block>* stack) {
    const size_t depth = stack->size();
    if (depth >= limits_.max_depth) {
      return ResourceLimitError(path_ + ":" + std::to_string(line_) +
                                ": hierarchy nesting exceeds the limit " +
                                std::to_string(limits_.max_depth));
    }
    if (motion_.skeleton.joints.size() >= limits_.max_joints) {
      return ResourceLimitError(path_ + ":" + std::to_string(line_) + ": more than " +
                                std::to_string(limits_.max_joints) + " joints (limit)");
    }
    std::string_view name = RestOfLine();
    bool brace = false;
    if (!name.empty() && name.back() == '{') {
      brace = true;
      name.remove_suffix(1);
      while (!name.empty() && IsSpace(static_cast<uint8_t>(name.back()))) name.remove_suffix(1);
    }
    if (name.empty()) return Corrupt(std::string(keyword) + " without a name");
    if (name.size() > 1024) return Corrupt(std::string(keyword) + " name longer than 1024 bytes");
    Joint j;
    j.name = std::string(name);
    j.parent = parent;
    motion_.skeleton.joints.push_back(std::move(j));
    const int idx = static_cast<int>(motion_.skeleton.joints.size() - 1);
    if (!brace) P25_RETURN_IF_ERROR(ExpectOpenBrace(std::string(keyword) + " " + JointLabel(idx)));
    stack->push_back({idx, false, false, false});
    return Status::Ok();
  }

  Status ParseMotion() {
    std::string_view tok;
    // "Frames:" N (also "Frames :" and "Frames:N").
    if (!NextToken(&tok)) return Truncated("file ends after MOTION, expected 'Frames:'");
    std::string_view number;
    if (EqualsIgnoreCase(tok, "Frames:")) {
    } else if (EqualsIgnoreCase(tok, "Frames")) {
      if (!NextToken(&tok) || tok.substr(0, 1) != ":") return Corrupt("expected ':' after Frames");
      if (tok.size() > 1) number = tok.substr(1);
    } else if (tok.size() > 7 && EqualsIgnoreCase(tok.substr(0, 7), "Frames:")) {
      number = tok.substr(7);
    } else {
      return Corrupt("expected 'Frames:', found " + Quote(tok));
    }
    if (number.empty() && !NextToken(&number)) return Truncated("file ends after 'Frames:'");
    double frames_d;
    const char* why = "";
    if (!ParseNumber(number, &frames_d, &why) || frames_d < 0 || frames_d != std::floor(frames_d)) {
      return Corrupt("frame count " + Quote(number) + " is not a non-negative integer");
    }
    const int frames_line = line_;
    // "Frame Time:" T.
    if (!NextToken(&tok) || !EqualsIgnoreCase(tok, "Frame")) {
      return Corrupt("expected 'Frame Time:' after the frame count");
    }
    if (!NextToken(&tok)) return Truncated("file ends in 'Frame Time:'");
    number = {};
    if (EqualsIgnoreCase(tok, "Time:")) {
    } else if (EqualsIgnoreCase(tok, "Time")) {
      if (!NextToken(&tok) || tok.substr(0, 1) != ":") {
        return Corrupt("expected ':' after Frame Time");
      }
      if (tok.size() > 1) number = tok.substr(1);
    } else if (tok.size() > 5 && EqualsIgnoreCase(tok.substr(0, 5), "Time:")) {
      number = tok.substr(5);
    } else {
      return Corrupt("expected 'Frame Time:', found 'Frame " + std::string(tok.substr(0, 40)) +
                     "'");
    }
    if (number.empty() && !NextToken(&number)) return Truncated("file ends after 'Frame Time:'");
    double ft;
    if (!ParseNumber(number, &ft, &why) || !(ft > 0)) {
      return Corrupt("frame time " + Quote(number) + " is not a positive number");
    }
    motion_.frame_time = ft;
    // The rest of the Frame Time line must be empty.
    if (!RestOfLine().empty()) return Corrupt("unexpected text after the frame time");

    const uint64_t nc = total_channels_;
    if (frames_d > 1e18) return ResourceLimitError(path_ + ": frame count too large");
    const uint64_t frames = static_cast<uint64_t>(frames_d);
    P25_RETURN_IF_ERROR(CheckLimit(frames, limits_.max_frames,
                                   path_ + ":" + std::to_string(frames_line) + ": frame count"));
    uint64_t values = 0, bytes = 0;
    if (!CheckedMul(frames, nc, &values) || !CheckedMul(values, sizeof(double), &bytes)) {
      return ResourceLimitError(path_ + ": frames * channels overflows");
    }
    P25_RETURN_IF_ERROR(CheckLimit(bytes, limits_.max_bytes, path_ + ": frame data bytes"));
    P25_RETURN_IF_ERROR(CheckLimit(values, limits_.max_array_elements, path_ + ": frame values"));
    // Each value takes at least one digit and one separator (the last may lack it).
    const uint64_t left = size_ - pos_;
    if (values > 0 && values * 2 - 1 > left + 1) {
      return TruncatedError(path_ + ":" + std::to_string(frames_line) + ": declares " +
                            std::to_string(frames) + " frames of " + std::to_string(nc) +
                            " values (at least " + std::to_string(values * 2 - 1) +
                            " bytes), but only " +
                            std::to_string(left) + " bytes are left");
    }
    motion_.frame_count = static_cast<size_t>(frames);
    if (nc == 0) {  // no channels: nothing to read per frame
      std::string_view extra;
      if (NextToken(&extra)) return Corrupt("values after MOTION although no joint has channels");
      return Status::Ok();
    }
    // Owner joint of each channel, for messages.
    std::vector<int> owner;
    owner.reserve(static_cast<size_t>(nc));
    for (size_t j = 0; j < motion_.skeleton.joints.size(); ++j) {
      for (size_t c = 0; c < motion_.skeleton.joints[j].channels.size(); ++c) {
        owner.push_back(static_cast<int>(j));
      }
    }
    motion_.values.resize(static_cast<size_t>(values));
    double* out = motion_.values.data();
    for (uint64_t f = 0; f < frames; ++f) {
      // Skip blank lines, then read one line of values.
      while (pos_ < size_ && IsSpace(data_[pos_])) {
        if (data_[pos_] == '\n') ++line_;
        ++pos_;
      }
      if (pos_ >= size_) {
        return Truncated("declares " + std::to_string(frames) + " frames, the data ends after " +
                         std::to_string(f));
      }
      uint64_t got = 0;
      while (pos_ < size_ && data_[pos_] != '\n') {
        if (IsLineSpace(data_[pos_])) {
          ++pos_;
          continue;
        }
        const size_t start = pos_;
        while (pos_ < size_ && !IsSpace(data_[pos_])) ++pos_;
        const std::string_view t(reinterpret_cast<const char*>(data_ + start), pos_ - start);
        if (got >= nc) {
          return Corrupt("frame " + std::to_string(f) + " has more than the " +
                         std::to_string(nc) + " values the hierarchy declares");
        }
        double v;
        if (!ParseNumber(t, &v, &why)) {
          const Joint& jt = motion_.skeleton.joints[owner[got]];
          return Corrupt("frame " + std::to_string(f) + " value " + std::to_string(got) +
                         " (joint '" + jt.name + "') " + Quote(t) + " " + why);
        }
        out[f * nc + got] = v;
        ++got;
      }
      if (got < nc) {
        const Joint& jt = motion_.skeleton.joints[owner[got == 0 ? 0 : got - 1]];
        return Corrupt("frame " + std::to_string(f) + " has " + std::to_string(got) + " of " +
                       std::to_string(nc) + " values (the line ends in joint '" + jt.name +
                       "', which declares " + std::to_string(jt.channels.size()) + " channels)");
      }
    }
    std::string_view extra;
    if (NextToken(&extra)) {
      return Corrupt("data after the last declared frame (" + std::to_string(frames) +
                     " frames declared): " + Quote(extra));
    }
    return Status::Ok();
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  int line_ = 1;
  const std::string& path_;
  const DecodeLimits& limits_;
  uint64_t total_channels_ = 0;
  Motion motion_;
};

}  // namespace

StatusOr<Motion> ReadBvh(const uint8_t* data, size_t size, const std::string& path,
                         const DecodeLimits& limits) {
  if (data == nullptr && size != 0) return InvalidArgumentError(path + ": null input");
  Parser p(data, size, path, limits);
  return p.Run();
}

StatusOr<Motion> ReadBvhFile(const std::string& path, const DecodeLimits& limits) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, limits.max_input_bytes, &bytes));
  const size_t slash = path.find_last_of('/');
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  return ReadBvh(bytes.data(), bytes.size(), name, limits);
}

}  // namespace p25::bba
