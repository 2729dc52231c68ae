// p25 mp4: the ISO base media file format box tree (ISO/IEC 14496-12), read and written through
// ONE registry table (box_registry.cc): 4CC, allowed parents, FullBox max version, at most one per
// parent, container or not, spec clause, and the body type. Each body type has Parse, Size, Write
// and Dump; WriteBox checks that the bytes written equal BoxSize().
//
// Parsing is safe for untrusted input: box sizes are checked against the enclosing box (size 1 =
// 64-bit largesize, size 0 = "to the end of the enclosing box/file"), nesting is bounded by
// DecodeLimits::max_depth, the number of boxes by max_nodes, every table count is checked against
// the bytes of its box before anything is allocated, and the total bytes a parse allocates for
// tables are bounded by max_bytes. Errors are Status values whose message carries the box path and
// absolute offset ("mp4: moov/trak[1]/mdia/minf/stbl/stsz sample_count 4294967295 exceeds box size
// at offset 0x2f1"). Unknown boxes (and mdat, free, skip) are kept as spans into the input, not
// copied: a parsed tree is valid only while the input buffer lives.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "mp4/boxes/byte_io.h"

namespace p25::mp4 {

constexpr uint32_t FourCc(const char (&s)[5]) {
  return (uint32_t(uint8_t(s[0])) << 24) | (uint32_t(uint8_t(s[1])) << 16) |
         (uint32_t(uint8_t(s[2])) << 8) | uint32_t(uint8_t(s[3]));
}
// "moov"; non-printable bytes are shown as "\xNN".
std::string FourCcString(uint32_t type);

struct Box;
struct BoxSpec;

// Key/value lines a box contributes to a dump ("timescale" -> "1000").
using DumpFields = std::vector<std::pair<std::string, std::string>>;

// State shared by one parse: limits, the current box path (for messages), counters.
struct ParseContext {
  const DecodeLimits* limits = nullptr;
  std::string path;         // "moov/trak[1]/mdia"
  uint64_t depth = 0;
  uint64_t boxes = 0;
  uint64_t allocated = 0;   // bytes of tables allocated so far

  // Checks a table of `count` entries of `entry_size` bytes against the bytes left in `r`, then
  // against the limits (max_frames for entry counts, max_bytes for the allocation). `what` is the
  // field name ("sample_count"), `at` the absolute offset of the count field.
  Status CheckTable(const ByteReader& r, uint64_t count, uint64_t entry_size, const char* what,
                    uint64_t at);
  Status Error(const std::string& what, uint64_t at) const;  // kCorruptData with path + offset
};

// The payload of one box type, after the header and the FullBox version/flags, before children.
class BoxBody {
 public:
  virtual ~BoxBody() = default;
  virtual Status Parse(ByteReader* r, Box* box, ParseContext* ctx) = 0;
  virtual uint64_t Size(const Box& box) const = 0;
  virtual Status Write(const Box& box, ByteWriter* w) const = 0;
  virtual void Dump(const Box& box, DumpFields* out) const = 0;
  // Called after the children were parsed (entry_count checks).
  virtual Status Finish(const Box& /*box*/, ParseContext* /*ctx*/) { return Status::Ok(); }
};

struct Box {
  uint32_t type = 0;
  uint8_t version = 0;  // FullBox only
  uint32_t flags = 0;   // FullBox only, 24 bits
  std::unique_ptr<BoxBody> body;
  std::vector<Box> children;
  // Set by the parser: absolute offset of the header, total size, whether largesize was used.
  uint64_t offset = 0;
  uint64_t parsed_size = 0;
  bool parsed_large_size = false;

  Box() = default;
  explicit Box(uint32_t t);  // creates the registered body (or a raw one)
  Box(Box&&) = default;
  Box& operator=(Box&&) = default;

  const BoxSpec* spec() const;
  // Typed body access; nullptr if the body is not a T.
  template <typename T>
  T* As() { return dynamic_cast<T*>(body.get()); }
  template <typename T>
  const T* As() const { return dynamic_cast<const T*>(body.get()); }
  // First child of `t`, or nullptr.
  const Box* Child(uint32_t t) const;
  Box* Child(uint32_t t);
  size_t CountChildren(uint32_t t) const;
  Box& Add(Box child) {
    children.push_back(std::move(child));
    return children.back();
  }
};

// One row of the registry.
struct BoxSpec {
  uint32_t type;
  const char* parents;  // space-separated parent 4CCs; "/" = file level; "*" = anywhere
  int max_version;      // -1: not a FullBox
  bool container;       // child boxes follow the body
  bool unique;          // at most one per parent
  const char* clause;   // "ISO/IEC 14496-12 §8.2.2"
  std::unique_ptr<BoxBody> (*make)();
};

// The registered spec for `type`, or nullptr (unknown boxes are kept raw).
const BoxSpec* FindBoxSpec(uint32_t type);
const std::vector<BoxSpec>& BoxRegistry();

// Parses a whole file (or any sequence of sibling boxes) into `out`. `base_offset` is the
// absolute offset of data[0]. On error `out` is left empty.
Status ParseBoxes(const uint8_t* data, size_t size, const DecodeLimits& limits,
                  std::vector<Box>* out, uint64_t base_offset = 0);

// Full encoded size of `box` (header + FullBox + body + children); largesize when it exceeds
// 32 bits.
uint64_t BoxSize(const Box& box);
// Appends `box`; fails (kInvalidArgument) if a body cannot be encoded or the bytes written differ
// from BoxSize(box) (a bug, reported instead of writing a broken file).
Status WriteBox(const Box& box, ByteWriter* w);
// Writes the 8- or 16-byte header of a box whose payload is `payload_size` bytes.
void WriteBoxHeader(uint32_t type, uint64_t payload_size, ByteWriter* w);

// A dump node: one box, its fields and its children (JSON-ready).
struct BoxDump {
  std::string type;
  uint64_t offset = 0;
  uint64_t size = 0;
  int version = -1;  // -1: not a FullBox
  uint32_t flags = 0;
  bool known = true;  // false: kept raw
  DumpFields fields;
  std::vector<BoxDump> children;
};
BoxDump DumpBox(const Box& box);
std::vector<BoxDump> DumpBoxes(const std::vector<Box>& boxes);
// Indented text, one box per line with its fields ("moov size=1234 @0x20").
std::string DumpText(const std::vector<BoxDump>& dumps);
// JSON array of box objects {"type","offset","size","version","flags","known","fields":{},
// "children":[]}.
std::string DumpJson(const std::vector<BoxDump>& dumps);

}  // namespace p25::mp4
