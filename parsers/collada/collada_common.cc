#include "parsers/collada/collada_common.h"

namespace p25::parsers::collada {

scene::AttributeSemantic SemanticFromCollada(const std::string& s) {
  using scene::AttributeSemantic;
  if (s == "POSITION") return AttributeSemantic::kPosition;
  if (s == "NORMAL") return AttributeSemantic::kNormal;
  if (s == "TEXCOORD" || s == "UV") return AttributeSemantic::kTexCoord;
  if (s == "COLOR") return AttributeSemantic::kColor;
  if (s == "TANGENT" || s == "TEXTANGENT") return AttributeSemantic::kTangent;
  return AttributeSemantic::kGeneric;
}

std::string StreamExtra(const std::string& url) {
  std::string e;
  for (char c : url) {
    switch (c) {
      case '&':
        e += "&amp;";
        break;
      case '<':
        e += "&lt;";
        break;
      case '>':
        e += "&gt;";
        break;
      case '"':
        e += "&quot;";
        break;
      default:
        e += c;
    }
  }
  return std::string("<extra><technique profile=\"") + kP25Profile + "\"><stream url=\"" + e +
         "\"/></technique></extra>";
}

bool InterpolationFromCollada(const std::string& s, scene::Interpolation* out) {
  using scene::Interpolation;
  if (s == "LINEAR") *out = Interpolation::kLinear;
  else if (s == "STEP") *out = Interpolation::kStep;
  else if (s == "BEZIER") *out = Interpolation::kBezier;
  else if (s == "HERMITE") *out = Interpolation::kHermite;
  else return false;
  return true;
}

const char* InterpolationToCollada(scene::Interpolation i) {
  using scene::Interpolation;
  switch (i) {
    case Interpolation::kLinear: return "LINEAR";
    case Interpolation::kStep: return "STEP";
    case Interpolation::kBezier: return "BEZIER";
    case Interpolation::kHermite: return "HERMITE";
    // glTF cubic splines carry Hermite tangents (glTF 2.0 §Appendix C).
    case Interpolation::kCubicSpline: return "HERMITE";
  }
  return "LINEAR";
}

}  // namespace p25::parsers::collada
