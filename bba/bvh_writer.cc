#include "bba/bvh_writer.h"

#include <charconv>
#include <utility>
#include <vector>

#include "base/file_io.h"

namespace p25::bba {
namespace {

void AppendNumber(std::string* out, double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, r.ptr);
}

void Indent(std::string* out, size_t depth) { out->append(depth, '\t'); }

}  // namespace

std::string FormatNumber(double v) {
  std::string s;
  AppendNumber(&s, v);
  return s;
}

StatusOr<std::string> WriteBvhToString(const Motion& m) {
  P25_RETURN_IF_ERROR(m.Validate());
  const Skeleton& s = m.skeleton;
  for (const Joint& j : s.joints) {
    if (j.name.empty() || j.name.find_first_of("\r\n{}") != std::string::npos ||
        j.name.front() == ' ' || j.name.back() == ' ' || j.name.front() == '\t' ||
        j.name.back() == '\t') {
      return InvalidArgumentError("bvh writer: joint name '" + j.name +
                                  "' cannot be written (empty, padded, or has a line break or "
                                  "brace)");
    }
  }
  const std::vector<std::vector<int>> children = s.Children();
  std::string out;
  out.reserve(64 * s.size() + m.values.size() * 10 + 64);
  out += "HIERARCHY\n";
  std::vector<int> order;  // depth-first order actually written
  order.reserve(s.size());
  // Explicit stack of (joint, next child index); no recursion.
  std::vector<std::pair<int, size_t>> stack;
  for (int root : s.Roots()) {
    stack.push_back({root, 0});
    out += "ROOT " + s.joints[root].name + "\n{\n";
    order.push_back(root);
    bool opened = true;
    while (!stack.empty()) {
      auto& [j, next] = stack.back();
      const size_t depth = stack.size();
      const Joint& joint = s.joints[j];
      if (opened) {
        Indent(&out, depth);
        out += "OFFSET ";
        for (int a = 0; a < 3; ++a) {
          if (a) out += ' ';
          AppendNumber(&out, joint.offset[a]);
        }
        out += '\n';
        Indent(&out, depth);
        out += "CHANNELS " + std::to_string(joint.channels.size());
        for (ChannelType c : joint.channels) {
          out += ' ';
          out += ChannelName(c);
        }
        out += '\n';
        opened = false;
      }
      if (next < children[j].size()) {
        const int c = children[j][next++];
        Indent(&out, depth);
        out += "JOINT " + s.joints[c].name + "\n";
        Indent(&out, depth);
        out += "{\n";
        order.push_back(c);
        stack.push_back({c, 0});
        opened = true;
        continue;
      }
      for (const Vec3& e : joint.end_sites) {
        Indent(&out, depth);
        out += "End Site\n";
        Indent(&out, depth);
        out += "{\n";
        Indent(&out, depth + 1);
        out += "OFFSET ";
        for (int a = 0; a < 3; ++a) {
          if (a) out += ' ';
          AppendNumber(&out, e[a]);
        }
        out += '\n';
        Indent(&out, depth);
        out += "}\n";
      }
      stack.pop_back();
      Indent(&out, depth - 1);
      out += "}\n";
    }
  }
  out += "MOTION\nFrames: " + std::to_string(m.frame_count) + "\nFrame Time: ";
  AppendNumber(&out, m.frame_time);
  out += '\n';
  const std::vector<size_t> offsets = s.ChannelOffsets();
  for (size_t f = 0; f < m.frame_count; ++f) {
    const double* v = m.Frame(f);
    bool first = true;
    for (int j : order) {
      for (size_t c = 0; c < s.joints[j].channels.size(); ++c) {
        if (!first) out += ' ';
        first = false;
        AppendNumber(&out, v[offsets[j] + c]);
      }
    }
    out += '\n';
  }
  return out;
}

Status WriteBvh(const Motion& m, const std::string& path) {
  P25_ASSIGN_OR_RETURN(std::string text, WriteBvhToString(m));
  return WriteFileAtomic(path, text);
}

}  // namespace p25::bba
