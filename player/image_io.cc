#include "player/image_io.h"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "base/file_io.h"

namespace p25::player {
namespace {

void Append(void* ctx, void* data, int size) {
  auto* out = static_cast<std::vector<uint8_t>*>(ctx);
  const uint8_t* p = static_cast<const uint8_t*>(data);
  out->insert(out->end(), p, p + size);
}

bool Differs(const uint8_t* px, const uint8_t bg[3]) {
  for (int c = 0; c < 3; ++c) {
    if (std::abs(int(px[c]) - int(bg[c])) > 16) return true;
  }
  return false;
}

}  // namespace

Status WritePng(const Image& img, const std::string& path) {
  if (img.width < 1 || img.height < 1 ||
      img.rgba.size() != size_t(img.width) * size_t(img.height) * 4) {
    return InvalidArgumentError("png: image of " + std::to_string(img.width) + "x" +
                                std::to_string(img.height) + " has " +
                                std::to_string(img.rgba.size()) + " bytes");
  }
  std::vector<uint8_t> bytes;
  if (!stbi_write_png_to_func(Append, &bytes, img.width, img.height, 4, img.rgba.data(),
                              img.width * 4)) {
    return IoError("png: cannot encode " + path);
  }
  return WriteFileAtomic(path, bytes);
}

StatusOr<Image> ReadImage(const std::string& path) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, 1u << 30, &bytes));
  int w = 0, h = 0, n = 0;
  stbi_uc* px = stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &n, 4);
  if (!px) {
    return CorruptDataError(path + ": not a readable image (" +
                            std::string(stbi_failure_reason() ? stbi_failure_reason() : "?") + ")");
  }
  Image img;
  img.width = w;
  img.height = h;
  img.rgba.assign(px, px + size_t(w) * size_t(h) * 4);
  stbi_image_free(px);
  return img;
}

double Psnr(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size()) return 0;
  double se = 0;
  size_t n = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgba[i + c]) - double(b.rgba[i + c]);
      se += d * d;
      ++n;
    }
  }
  if (se == 0) return std::numeric_limits<double>::infinity();
  return 10 * std::log10(255.0 * 255.0 / (se / double(n)));
}

double MaskIoU(const Image& a, const Image& b, const uint8_t bg[3]) {
  if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size()) return 0;
  size_t inter = 0, uni = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    const bool x = Differs(&a.rgba[i], bg), y = Differs(&b.rgba[i], bg);
    inter += x && y;
    uni += x || y;
  }
  return uni == 0 ? 1.0 : double(inter) / double(uni);
}

size_t ForegroundPixels(const Image& img, const uint8_t bg[3]) {
  size_t n = 0;
  for (size_t i = 0; i + 3 < img.rgba.size(); i += 4) n += Differs(&img.rgba[i], bg);
  return n;
}

}  // namespace p25::player
