// Human- and machine-readable descriptions of a scene and its stream split (p25info's output).
#pragma once

#include <string>

#include "base/json_writer.h"
#include "scene/scene.h"
#include "scene/stream_split.h"

namespace p25::scene {

// The node tree as indented text: nodes with their transform ops, geometry instances with
// per-primitive counts and attributes, kept extras; then a summary of materials, textures,
// skins and animations.
std::string DescribeSceneTree(const Scene& scene);
// The stream split as a table: one line per payload (kind, owner, elements, raw bytes, detail).
std::string DescribeStreamSplit(const std::vector<PayloadSummary>& summary);

// The same information as JSON members written into an open object of `w`: "scene" (tree) and
// "streams" (array of payload summaries).
void WriteSceneJson(const Scene& scene, JsonWriter* w);
void WriteStreamSplitJson(const std::vector<PayloadSummary>& summary, JsonWriter* w);

}  // namespace p25::scene
