#include "bba/skeleton.h"

#include <cctype>

namespace p25::bba {
namespace {

constexpr const char* kChannelNames[kChannelTypeCount] = {
    "Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation",
    "Zrotation", "Xscale",    "Yscale",    "Zscale"};

bool EqualsIgnoreCase(const std::string& a, const char* b) {
  size_t i = 0;
  for (; i < a.size() && b[i]; ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return i == a.size() && b[i] == 0;
}

}  // namespace

const char* ChannelName(ChannelType c) {
  const int v = static_cast<int>(c);
  return v >= 0 && v < kChannelTypeCount ? kChannelNames[v] : "?";
}

bool ParseChannelName(const std::string& name, ChannelType* out) {
  for (int i = 0; i < kChannelTypeCount; ++i) {
    if (EqualsIgnoreCase(name, kChannelNames[i])) {
      *out = static_cast<ChannelType>(i);
      return true;
    }
  }
  return false;
}

size_t Skeleton::ChannelCount() const {
  size_t n = 0;
  for (const Joint& j : joints) n += j.channels.size();
  return n;
}

std::vector<size_t> Skeleton::ChannelOffsets() const {
  std::vector<size_t> out(joints.size());
  size_t n = 0;
  for (size_t i = 0; i < joints.size(); ++i) {
    out[i] = n;
    n += joints[i].channels.size();
  }
  return out;
}

std::vector<int> Skeleton::Roots() const {
  std::vector<int> r;
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].parent < 0) r.push_back(static_cast<int>(i));
  }
  return r;
}

std::vector<std::vector<int>> Skeleton::Children() const {
  std::vector<std::vector<int>> c(joints.size());
  for (size_t i = 0; i < joints.size(); ++i) {
    const int p = joints[i].parent;
    if (p >= 0 && static_cast<size_t>(p) < joints.size()) c[p].push_back(static_cast<int>(i));
  }
  return c;
}

int Skeleton::Find(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool Skeleton::RotationOrder(int j, std::array<int, 3>* axes) const {
  int n = 0;
  bool seen[3] = {false, false, false};
  for (ChannelType c : joints[j].channels) {
    if (!IsRotation(c)) continue;
    const int a = ChannelAxis(c);
    if (n >= 3 || seen[a]) return false;
    seen[a] = true;
    (*axes)[n++] = a;
  }
  return n == 3;
}

Status Skeleton::Validate() const {
  for (size_t i = 0; i < joints.size(); ++i) {
    const int p = joints[i].parent;
    if (p >= static_cast<int>(i) || p < -1) {
      return InvalidArgumentError("skeleton: joint " + std::to_string(i) + " '" + joints[i].name +
                                  "' has parent " + std::to_string(p) +
                                  " (parents must precede children)");
    }
  }
  return Status::Ok();
}

}  // namespace p25::bba
