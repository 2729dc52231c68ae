// SC3DMC bitstream code points (ISO/IEC 14496-16 AMD1 SC3DMC as used by ISO/IEC 14496-25).
//
// The normative ISO tables were not available; the values below follow the digest
// (/work/shared/specs/sc3dmc.md, cited as "digest §x.y") which transcribes Open3DGC. Code points
// marked "p25" are decisions of this project, documented in docs/bitstream.md.
#pragma once

#include <cstdint>

namespace p25::codec {

// digest §3.2 field 1: SC3DMC start code (0x1F2, o3dgc's dynamic-vector stream, is not supported).
inline constexpr uint32_t kSc3dmcStartCode = 0x000001F1;

// digest §3.1: the two serialisations of the same syntax.
enum class StreamFlavour : uint8_t {
  kAscii = 1,   // every byte a 7-bit symbol, no arithmetic coding
  kBinary = 2,  // little-endian words, AC/EGC payloads
};

// digest §3.2 field 3 (encoding mode).
enum class EncodingMode : uint8_t {
  kQbcr = 0,  // not implemented (no public syntax)
  kSva = 1,   // not implemented (no public syntax)
  kTfan = 2,
};

// digest §3.5: prediction code points (bits 0-2 of an array's mode byte).
enum class PredictionMode : uint8_t {
  kNone = 0,
  kDifferential = 1,
  kXor = 2,                   // declared, never implemented publicly: rejected
  kAdaptiveDifferential = 3,  // declared, never implemented publicly: rejected
  kCircularDifferential = 4,  // declared, never implemented publicly: rejected
  kParallelogram = 5,
  kSurfaceNormal = 6,  // o3dgc extension, normals only
  // [p25] TFAN float arrays: the rounded mean of the vertex's parallelograms, no predictor
  // index (docs/bitstream.md §1.5); p25's encoder picks it over 5 when its estimate is smaller.
  kParallelogramMean = 7,
};

// digest §3.5: binarization code points (bits 4-6 of an array's mode byte).
enum class Binarization : uint8_t {
  kFixedLength = 0,  // not implemented
  kBpc = 1,          // not implemented
  kFourC = 2,        // not implemented
  kAc = 3,           // not implemented
  kAcEgc = 4,        // binary flavour
  kAscii = 5,        // ASCII flavour (o3dgc extension)
};

// digest §3.2 field 12: float attribute types.
enum class FloatAttributeType : uint8_t {
  kUnknown = 0,
  kPosition = 1,
  kNormal = 2,
  kColor = 3,
  kTexCoord = 4,
  kWeight = 5,
};

// digest §3.2 field 13: int attribute types.
enum class IntAttributeType : uint8_t {
  kUnknown = 0,
  kIndex = 1,
  kJointId = 2,
  kIndexBufferId = 3,
};

// digest §3.2 field 5: header flag bits.
inline constexpr uint8_t kFlagCcw = 1 << 0;
inline constexpr uint8_t kFlagSolid = 1 << 1;
inline constexpr uint8_t kFlagConvex = 1 << 2;
inline constexpr uint8_t kFlagTriangularMesh = 1 << 3;

// digest §3.4.1: TFAN connectivity flags byte.
// Bit 0 is reserved by o3dgc ("vertex order", rejected there); p25 uses it for its vertex-order
// sub-stream (docs/bitstream.md, "p25 vertex order").
inline constexpr uint8_t kTfanVertexOrder = 1 << 0;
inline constexpr uint8_t kTfanTriangleOrder = 1 << 1;
// [p25] Bit 2: the five sub-streams are one context-coded block (docs/bitstream.md §1.4.1,
// codec/tfan/tfan_contexts.h); binary flavour only. o3dgc has no use for bits 2-7.
inline constexpr uint8_t kTfanContexts = 1 << 2;
// [p25] Bit 3, only with bit 2: the block's revision-2 models (docs/bitstream.md §1.4.1).
inline constexpr uint8_t kTfanContexts2 = 1 << 3;

// digest §3.4.2: alphabet parameters of the TFAN sub-streams (binary flavour).
inline constexpr uint32_t kTfanNumFansM = 4;
inline constexpr uint32_t kTfanDegreesM = 16;
inline constexpr uint32_t kTfanConfigsM = 10;
inline constexpr uint32_t kTfanIndicesM = 8;
inline constexpr uint32_t kTfanOrderM = 16;  // triangle order and p25 vertex order
inline constexpr uint32_t kTfanNumConfigs = 10;

// digest §3.4.2: IntACEGC blocks store (minimum + 2147483647).
inline constexpr int64_t kIntAcEgcMinOffset = 2147483647;

// digest §3.5: o3dgc writes escape threshold M = 256 and Exp-Golomb order k = 0 in each array's
// AC preamble; two prediction candidates at most; 3-symbol predictor-index model.
inline constexpr uint32_t kDefaultAttributeM = 256;
inline constexpr uint32_t kMaxPredictionCandidates = 2;
inline constexpr uint32_t kSurfaceNormalOrientationSymbols = 12;

// digest §3.9: o3dgc's fixed arrays limit attribute dimension to < 32.
inline constexpr uint32_t kMaxAttributeDim = 31;
// digest §3.3: quantization bits usable as a shift; 0 = p25 "no quantization" (float32 exact).
inline constexpr uint32_t kMaxQuantBits = 31;

}  // namespace p25::codec
