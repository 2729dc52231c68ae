// The canonical dump of a decoded scene: a byte string that two decoders agree on exactly when
// they decoded the same scene, and its MD5 (p25dec --md5 / --verify, the conformance suite).
// docs/conformance.md specifies the layout: a version line, then the node tree in depth-first
// order from the roots (kind, id, composed local matrix as float64), then every geometry's
// primitives in order (face sizes, corner indices, each attribute's descriptor, values as
// float32 or int32 and index array), materials (colours as float32, texture indices), and
// texture bytes; all integers and floats little-endian.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace p25::scene {

std::vector<uint8_t> CanonicalDump(const Scene& scene);
std::string CanonicalMd5(const Scene& scene);

}  // namespace p25::scene
