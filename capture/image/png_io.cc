#include "capture/image/png_io.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "base/file_io.h"
#include "capture/frame.h"

namespace p25::capture {
namespace {

// State shared with libpng's C callbacks. Only plain data lives in the frames that setjmp may
// unwind; every C++ object with a destructor is owned by the caller of the setjmp frame.
struct ReadState {
  const uint8_t* data = nullptr;
  size_t size = 0;
  size_t pos = 0;
  char error[256] = {0};
};

void OnError(png_structp png, png_const_charp message) {
  auto* state = static_cast<ReadState*>(png_get_error_ptr(png));
  if (state) std::snprintf(state->error, sizeof(state->error), "%s", message);
  png_longjmp(png, 1);
}

void OnWarning(png_structp, png_const_charp) {}

void OnRead(png_structp png, png_bytep out, png_size_t length) {
  auto* state = static_cast<ReadState*>(png_get_io_ptr(png));
  if (length > state->size - state->pos) {
    png_error(png, "unexpected end of data");
  }
  std::memcpy(out, state->data + state->pos, length);
  state->pos += length;
}

struct Header {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0, channels = 0, out_depth = 0;
};

// Reads the header (phase 1) or the pixels into `pixels` (phase 2, rows of `row_bytes`). Returns
// false on a libpng error (message in state->error). No C++ object with a destructor is created in
// this frame, so longjmp out of libpng is safe.
bool RunPng(ReadState* state, Header* header, uint8_t* pixels, size_t row_bytes) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, state, OnError, OnWarning);
  if (!png) {
    std::snprintf(state->error, sizeof(state->error), "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(state->error, sizeof(state->error), "out of memory");
    return false;
  }
  // volatile: `rows` is set after setjmp, and a longjmp from png_read_image/png_read_end must see
  // the pointer to free it (a non-volatile local may be restored from a register: a leak the
  // capture_frames_fuzzer found).
  png_bytep* volatile rows = nullptr;
  if (setjmp(png_jmpbuf(png))) {
    if (rows) png_free(png, rows);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  state->pos = 0;
  png_set_read_fn(png, state, OnRead);
  png_set_user_limits(png, kMaxFrameSide, kMaxFrameSide);
  png_set_chunk_cache_max(png, 1000);
  png_set_chunk_malloc_max(png, 8u << 20);
  png_read_info(png, info);
  int color = png_get_color_type(png, info);
  int depth = png_get_bit_depth(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (depth == 16) png_set_swap(png);  // host order (little-endian machines)
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  header->width = png_get_image_width(png, info);
  header->height = png_get_image_height(png, info);
  header->out_depth = png_get_bit_depth(png, info);
  header->channels = png_get_channels(png, info);
  if (pixels) {
    if (png_get_rowbytes(png, info) != row_bytes) {
      png_error(png, "row size changed between passes");
    }
    rows = static_cast<png_bytep*>(png_malloc(png, sizeof(png_bytep) * header->height));
    for (png_uint_32 y = 0; y < header->height; ++y) rows[y] = pixels + size_t(y) * row_bytes;
    png_read_image(png, rows);
    png_read_end(png, nullptr);
    png_free(png, rows);
    rows = nullptr;
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

StatusOr<Image> DecodePng(const uint8_t* data, size_t size, const std::string& what,
                          const DecodeLimits& limits) {
  if (size < 8 || png_sig_cmp(data, 0, 8) != 0) {
    return CorruptDataError(what + ": not a PNG file (bad signature)");
  }
  ReadState state;
  state.data = data;
  state.size = size;
  Header header;
  if (!RunPng(&state, &header, nullptr, 0)) {
    return CorruptDataError(what + ": PNG header: " + state.error);
  }
  if (header.out_depth != 8 && header.out_depth != 16) {
    return UnsupportedError(what + ": PNG bit depth " + std::to_string(header.out_depth));
  }
  uint64_t samples = 0;
  if (!CheckedMul(uint64_t(header.width) * header.height, uint64_t(header.channels), &samples)) {
    return ResourceLimitError(what + ": PNG size overflows");
  }
  P25_RETURN_IF_ERROR(CheckLimit(samples, limits.max_array_elements, what + ": PNG samples"));
  P25_RETURN_IF_ERROR(
      CheckLimit(samples * (header.out_depth / 8), limits.max_bytes, what + ": PNG bytes"));
  Image image;
  image.width = int(header.width);
  image.height = int(header.height);
  image.channels = header.channels;
  image.bit_depth = header.out_depth;
  const size_t row_bytes = size_t(header.width) * header.channels * (header.out_depth / 8);
  uint8_t* pixels = nullptr;
  if (image.bit_depth == 8) {
    image.u8.resize(samples);
    pixels = image.u8.data();
  } else {
    image.u16.resize(samples);
    pixels = reinterpret_cast<uint8_t*>(image.u16.data());
  }
  if (!RunPng(&state, &header, pixels, row_bytes)) {
    return CorruptDataError(what + ": PNG data: " + state.error);
  }
  return image;
}

StatusOr<Image> ReadPng(const std::string& path, const DecodeLimits& limits) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, limits.max_input_bytes, &bytes));
  return DecodePng(bytes.data(), bytes.size(), path, limits);
}

namespace {

struct WriteState {
  std::vector<uint8_t>* out = nullptr;
  char error[256] = {0};
};

void OnWrite(png_structp png, png_bytep data, png_size_t length) {
  auto* state = static_cast<WriteState*>(png_get_io_ptr(png));
  state->out->insert(state->out->end(), data, data + length);
}

void OnFlush(png_structp) {}

void OnWriteError(png_structp png, png_const_charp message) {
  auto* state = static_cast<WriteState*>(png_get_error_ptr(png));
  if (state) std::snprintf(state->error, sizeof(state->error), "%s", message);
  png_longjmp(png, 1);
}

bool RunWrite(WriteState* state, const Image& image, const uint8_t* pixels, size_t row_bytes) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, state, OnWriteError, OnWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  static const int kColor[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  png_set_write_fn(png, state, OnWrite, OnFlush);
  png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), image.bit_depth,
               kColor[image.channels], PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  if (image.bit_depth == 16) png_set_swap(png);
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png, const_cast<png_bytep>(pixels + size_t(y) * row_bytes));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

StatusOr<std::vector<uint8_t>> EncodePng(const Image& image) {
  if (image.width < 1 || image.height < 1 || image.width > kMaxFrameSide ||
      image.height > kMaxFrameSide || image.channels < 1 || image.channels > 4 ||
      (image.bit_depth != 8 && image.bit_depth != 16)) {
    return InvalidArgumentError("png: cannot encode a " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " image with " +
                                std::to_string(image.channels) + " channels of " +
                                std::to_string(image.bit_depth) + " bits");
  }
  const size_t have = image.bit_depth == 8 ? image.u8.size() : image.u16.size();
  if (have != image.samples()) {
    return InvalidArgumentError("png: image holds " + std::to_string(have) + " samples, not " +
                                std::to_string(image.samples()));
  }
  std::vector<uint8_t> out;
  WriteState state;
  state.out = &out;
  const uint8_t* pixels =
      image.bit_depth == 8 ? image.u8.data() : reinterpret_cast<const uint8_t*>(image.u16.data());
  const size_t row_bytes = size_t(image.width) * image.channels * (image.bit_depth / 8);
  if (!RunWrite(&state, image, pixels, row_bytes)) {
    return InvalidArgumentError(std::string("png: encoding failed: ") + state.error);
  }
  return out;
}

Status WritePng(const std::string& path, const Image& image) {
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, EncodePng(image));
  return WriteFileAtomic(path, bytes);
}

}  // namespace p25::capture
