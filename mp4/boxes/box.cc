// Generic box tree parse / size / write / dump over the registry (box_registry.cc).
#include "mp4/boxes/box.h"

#include <cstring>

#include "base/json_writer.h"
#include "mp4/boxes/box_types.h"

namespace p25::mp4 {

std::string FourCcString(uint32_t type) {
  std::string s;
  for (int i = 3; i >= 0; --i) {
    uint8_t c = static_cast<uint8_t>(type >> (8 * i));
    if (c >= 0x20 && c < 0x7F && c != '\\' && c != '"') {
      s.push_back(static_cast<char>(c));
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      s += buf;
    }
  }
  return s;
}

Status ParseContext::Error(const std::string& what, uint64_t at) const {
  return CorruptDataError("mp4: " + path + " " + what + " at offset " + HexOffset(at));
}

Status ParseContext::CheckTable(const ByteReader& r, uint64_t count, uint64_t entry_size,
                                const char* what, uint64_t at) {
  uint64_t bytes = 0;
  if (!CheckedMul(count, entry_size, &bytes) || bytes > r.remaining()) {
    return Error(std::string(what) + " " + std::to_string(count) + " exceeds box size", at);
  }
  if (count > limits->max_frames) {
    return ResourceLimitError("mp4: " + path + " " + what + " " + std::to_string(count) +
                              " exceeds the limit " + std::to_string(limits->max_frames) +
                              " at offset " + HexOffset(at));
  }
  // In-memory entries are at most 8 bytes each, so 2 * bytes bounds the allocation.
  allocated += 2 * bytes;
  if (allocated > limits->max_bytes) {
    return ResourceLimitError("mp4: " + path + " tables exceed the memory limit " +
                              std::to_string(limits->max_bytes) + " at offset " + HexOffset(at));
  }
  return Status::Ok();
}

Box::Box(uint32_t t) : type(t) {
  const BoxSpec* s = FindBoxSpec(t);
  body = s ? s->make() : std::make_unique<RawBody>();
}

const BoxSpec* Box::spec() const { return FindBoxSpec(type); }

const Box* Box::Child(uint32_t t) const {
  for (const Box& c : children) {
    if (c.type == t) return &c;
  }
  return nullptr;
}
Box* Box::Child(uint32_t t) {
  for (Box& c : children) {
    if (c.type == t) return &c;
  }
  return nullptr;
}
size_t Box::CountChildren(uint32_t t) const {
  size_t n = 0;
  for (const Box& c : children) n += c.type == t;
  return n;
}

namespace {

bool ParentAllowed(const BoxSpec& spec, uint32_t parent) {
  const char* p = spec.parents;
  if (std::strcmp(p, "*") == 0) return true;
  const std::string want = parent == 0 ? "/" : FourCcString(parent);
  // tokens are 4 characters ("url " contains a space, so split on fixed width + one space)
  for (size_t i = 0; p[i];) {
    size_t len = (p[i] == '/') ? 1 : 4;
    if (std::strlen(p + i) < len) break;
    if (std::string(p + i, len) == want) return true;
    i += len;
    if (p[i] == ' ') ++i;
  }
  return false;
}

Status ParseList(ByteReader* r, uint32_t parent_type, ParseContext* ctx, std::vector<Box>* out);

Status ParseOne(ByteReader* r, uint32_t parent_type, size_t sibling_index, ParseContext* ctx,
                std::vector<Box>* siblings) {
  const uint64_t at = r->offset();
  const std::string parent_path = ctx->path;
  const std::string where = parent_path.empty() ? "file" : parent_path;
  if (++ctx->boxes > ctx->limits->max_nodes) {
    return ResourceLimitError("mp4: more than " + std::to_string(ctx->limits->max_nodes) +
                              " boxes at offset " + HexOffset(at));
  }
  if (r->remaining() < 8) {
    return CorruptDataError("mp4: " + where + " has " + std::to_string(r->remaining()) +
                            " trailing bytes, too few for a box header, at offset " +
                            HexOffset(at));
  }
  uint32_t size32, type;
  P25_RETURN_IF_ERROR(r->U32(&size32, "box size"));
  P25_RETURN_IF_ERROR(r->U32(&type, "box type"));
  uint64_t size = size32;
  uint64_t header = 8;
  bool large = false;
  if (size32 == 1) {
    P25_RETURN_IF_ERROR(r->U64(&size, "box largesize"));
    header = 16;
    large = true;
  } else if (size32 == 0) {
    size = 8 + r->remaining();  // to the end of the enclosing box / file
  }
  // Path segment: trak is always indexed (trak[0], trak[1]...); other repeats get [i] for i > 0.
  size_t index = 0;
  for (const Box& b : *siblings) index += b.type == type;
  (void)sibling_index;
  std::string seg = FourCcString(type);
  if (type == FourCc("trak") || index > 0) seg += "[" + std::to_string(index) + "]";
  ctx->path = parent_path.empty() ? seg : parent_path + "/" + seg;
  if (size < header) {
    return CorruptDataError("mp4: " + ctx->path + " box size " + std::to_string(size) +
                            " is smaller than its header at offset " + HexOffset(at));
  }
  if (size - header > r->remaining()) {
    return CorruptDataError("mp4: " + ctx->path + " box size " + std::to_string(size) +
                            " exceeds the " + std::to_string(r->remaining() + header) +
                            " bytes left in " + where + " at offset " + HexOffset(at));
  }
  ByteReader payload(nullptr, 0);
  P25_RETURN_IF_ERROR(r->Sub(static_cast<size_t>(size - header), &payload, "box payload"));

  const BoxSpec* spec = FindBoxSpec(type);
  Box box;
  box.type = type;
  box.offset = at;
  box.parsed_size = size;
  box.parsed_large_size = large;
  if (spec) {
    if (!ParentAllowed(*spec, parent_type)) {
      return CorruptDataError("mp4: " + ctx->path + " is not allowed inside " + where +
                              " at offset " + HexOffset(at));
    }
    if (spec->unique && index > 0) {
      return CorruptDataError("mp4: " + ctx->path + " duplicate " + FourCcString(type) +
                              " box in " + where + " at offset " + HexOffset(at));
    }
    if (spec->max_version >= 0) {
      uint8_t v = 0;
      uint32_t f = 0;
      P25_RETURN_IF_ERROR(payload.U8(&v, "FullBox version"));
      P25_RETURN_IF_ERROR(payload.U24(&f, "FullBox flags"));
      if (v > spec->max_version) {
        return UnsupportedError("mp4: " + ctx->path + " version " + std::to_string(v) +
                                " is not supported (max " + std::to_string(spec->max_version) +
                                ") at offset " + HexOffset(at));
      }
      box.version = v;
      box.flags = f;
    }
    box.body = spec->make();
  } else {
    box.body = std::make_unique<RawBody>();
  }
  P25_RETURN_IF_ERROR(box.body->Parse(&payload, &box, ctx));
  if (spec && spec->container) {
    if (ctx->depth + 1 > ctx->limits->max_depth) {
      return ResourceLimitError("mp4: " + ctx->path + " nesting deeper than " +
                                std::to_string(ctx->limits->max_depth) + " at offset " +
                                HexOffset(at));
    }
    ++ctx->depth;
    P25_RETURN_IF_ERROR(ParseList(&payload, type, ctx, &box.children));
    --ctx->depth;
  } else if (!payload.empty()) {
    return CorruptDataError("mp4: " + ctx->path + " has " + std::to_string(payload.remaining()) +
                            " trailing bytes at offset " + HexOffset(payload.offset()));
  }
  P25_RETURN_IF_ERROR(box.body->Finish(box, ctx));
  siblings->push_back(std::move(box));
  ctx->path = parent_path;
  return Status::Ok();
}

Status ParseList(ByteReader* r, uint32_t parent_type, ParseContext* ctx, std::vector<Box>* out) {
  while (!r->empty()) {
    P25_RETURN_IF_ERROR(ParseOne(r, parent_type, out->size(), ctx, out));
  }
  return Status::Ok();
}

}  // namespace

Status ParseBoxes(const uint8_t* data, size_t size, const DecodeLimits& limits,
                  std::vector<Box>* out, uint64_t base_offset) {
  out->clear();
  if (size > limits.max_input_bytes) {
    return ResourceLimitError("mp4: input of " + std::to_string(size) +
                              " bytes exceeds the limit " + std::to_string(limits.max_input_bytes));
  }
  ParseContext ctx;
  ctx.limits = &limits;
  ByteReader r(data, size, base_offset);
  std::vector<Box> boxes;
  P25_RETURN_IF_ERROR(ParseList(&r, 0, &ctx, &boxes));
  *out = std::move(boxes);
  return Status::Ok();
}

static uint64_t PayloadSize(const Box& box) {
  const BoxSpec* spec = box.spec();
  uint64_t s = (spec && spec->max_version >= 0) ? 4 : 0;
  s += box.body ? box.body->Size(box) : 0;
  for (const Box& c : box.children) s += BoxSize(c);
  return s;
}

uint64_t BoxSize(const Box& box) {
  uint64_t p = PayloadSize(box);
  return p + (p + 8 > UINT32_MAX ? 16 : 8);
}

void WriteBoxHeader(uint32_t type, uint64_t payload_size, ByteWriter* w) {
  if (payload_size + 8 > UINT32_MAX) {
    w->U32(1);
    w->U32(type);
    w->U64(payload_size + 16);
  } else {
    w->U32(payload_size + 8);
    w->U32(type);
  }
}

Status WriteBox(const Box& box, ByteWriter* w) {
  const uint64_t size = BoxSize(box);
  const size_t start = w->size();
  WriteBoxHeader(box.type, PayloadSize(box), w);
  const BoxSpec* spec = box.spec();
  if (spec && spec->max_version >= 0) {
    if (box.version > spec->max_version) {
      return InvalidArgumentError("mp4: cannot write " + FourCcString(box.type) + " version " +
                                  std::to_string(box.version));
    }
    w->U8(box.version);
    w->U24(box.flags & 0xFFFFFF);
  }
  if (box.body) P25_RETURN_IF_ERROR(box.body->Write(box, w));
  for (const Box& c : box.children) P25_RETURN_IF_ERROR(WriteBox(c, w));
  if (w->size() - start != size) {
    return InvalidArgumentError("mp4: internal error: " + FourCcString(box.type) + " wrote " +
                                std::to_string(w->size() - start) + " bytes, Size() said " +
                                std::to_string(size));
  }
  return Status::Ok();
}

BoxDump DumpBox(const Box& box) {
  BoxDump d;
  d.type = FourCcString(box.type);
  d.offset = box.offset;
  d.size = box.parsed_size ? box.parsed_size : BoxSize(box);
  const BoxSpec* spec = box.spec();
  d.known = spec != nullptr;
  if (spec && spec->max_version >= 0) {
    d.version = box.version;
    d.flags = box.flags;
  }
  if (box.body) box.body->Dump(box, &d.fields);
  for (const Box& c : box.children) d.children.push_back(DumpBox(c));
  return d;
}

std::vector<BoxDump> DumpBoxes(const std::vector<Box>& boxes) {
  std::vector<BoxDump> out;
  for (const Box& b : boxes) out.push_back(DumpBox(b));
  return out;
}

static void DumpTextRec(const BoxDump& d, int indent, std::string* out) {
  out->append(indent * 2, ' ');
  *out += d.type + " size=" + std::to_string(d.size) + " @" + HexOffset(d.offset);
  if (d.version >= 0) {
    *out += " v" + std::to_string(d.version) + " flags=" + HexOffset(d.flags);
  }
  if (!d.known) *out += " (unknown, kept raw)";
  for (const auto& f : d.fields) *out += " " + f.first + "=" + f.second;
  *out += "\n";
  for (const BoxDump& c : d.children) DumpTextRec(c, indent + 1, out);
}

std::string DumpText(const std::vector<BoxDump>& dumps) {
  std::string out;
  for (const BoxDump& d : dumps) DumpTextRec(d, 0, &out);
  return out;
}

static void DumpJsonRec(const BoxDump& d, JsonWriter* j) {
  j->BeginObject();
  j->Field("type", d.type);
  j->Field("offset", d.offset);
  j->Field("size", d.size);
  if (d.version >= 0) {
    j->Field("version", d.version);
    j->Field("flags", static_cast<uint64_t>(d.flags));
  }
  j->Field("known", d.known);
  j->Key("fields").BeginObject();
  for (const auto& f : d.fields) j->Field(f.first, f.second);
  j->EndObject();
  j->Key("children").BeginArray();
  for (const BoxDump& c : d.children) DumpJsonRec(c, j);
  j->EndArray();
  j->EndObject();
}

std::string DumpJson(const std::vector<BoxDump>& dumps) {
  JsonWriter j;
  j.BeginArray();
  for (const BoxDump& d : dumps) DumpJsonRec(d, &j);
  j.EndArray();
  return j.str();
}

}  // namespace p25::mp4
