#include "capture/sources/tiff_io.h"

#include <tiffio.h>
#include <unistd.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>

#include "base/file_io.h"

namespace p25::capture {
namespace {

// The bytes libtiff reads from, and what it reported.
struct MemFile {
  const uint8_t* data = nullptr;
  size_t size = 0;
  toff_t pos = 0;
  std::string first_error;
  std::vector<std::string> warnings;
};

std::string Format(const char* module, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  return module != nullptr && *module ? std::string(module) + ": " + buf : std::string(buf);
}

int OnError(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
  MemFile* f = static_cast<MemFile*>(user);
  if (f->first_error.empty()) f->first_error = Format(module, fmt, ap);
  return 1;  // handled: libtiff does not call the global handler
}

int OnWarning(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
  MemFile* f = static_cast<MemFile*>(user);
  if (f->warnings.size() < 16) f->warnings.push_back(Format(module, fmt, ap));
  return 1;
}

tsize_t MemRead(thandle_t h, tdata_t buf, tsize_t n) {
  MemFile* f = static_cast<MemFile*>(h);
  if (n <= 0 || f->pos >= f->size) return 0;
  const size_t k = std::min<size_t>(size_t(n), f->size - size_t(f->pos));
  std::memcpy(buf, f->data + f->pos, k);
  f->pos += k;
  return tsize_t(k);
}
tsize_t MemWrite(thandle_t, tdata_t, tsize_t) { return 0; }
toff_t MemSeek(thandle_t h, toff_t off, int whence) {
  MemFile* f = static_cast<MemFile*>(h);
  uint64_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? f->pos : f->size;
  if (off > UINT64_MAX - base) return toff_t(-1);
  f->pos = base + off;  // past the end is allowed; reads there return 0 bytes
  return f->pos;
}
int MemClose(thandle_t) { return 0; }
toff_t MemSize(thandle_t h) { return static_cast<MemFile*>(h)->size; }
int NoMap(thandle_t, tdata_t*, toff_t*) { return 0; }
void NoUnmap(thandle_t, tdata_t, toff_t) {}

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};
struct OptionsFree {
  void operator()(TIFFOpenOptions* o) const { TIFFOpenOptionsFree(o); }
};

}  // namespace

StatusOr<TiffImage> DecodeTiff(const uint8_t* data, size_t size, const std::string& what,
                               const DecodeLimits& limits) {
  P25_RETURN_IF_ERROR(CheckLimit(size, limits.max_input_bytes, what + ": input bytes"));
  MemFile mem;
  mem.data = data;
  mem.size = size;
  std::unique_ptr<TIFFOpenOptions, OptionsFree> opts(TIFFOpenOptionsAlloc());
  TIFFOpenOptionsSetErrorHandlerExtR(opts.get(), OnError, &mem);
  TIFFOpenOptionsSetWarningHandlerExtR(opts.get(), OnWarning, &mem);
  // libtiff's own cap on one allocation is a safety net behind the checks below (which give the
  // kResourceLimit errors): never below 64 MiB, so small limits still report through p25.
  TIFFOpenOptionsSetMaxSingleMemAlloc(
      opts.get(), tmsize_t(std::clamp<uint64_t>(limits.max_bytes, 64ull << 20, 1ull << 31)));
  // "m": no memory mapping; "h": read only the header until asked.
  std::unique_ptr<TIFF, TiffCloser> tif(TIFFClientOpenExt(what.c_str(), "rm", &mem, MemRead,
                                                          MemWrite, MemSeek, MemClose, MemSize,
                                                          NoMap, NoUnmap, opts.get()));
  auto libtiff_error = [&](const std::string& fallback) {
    return CorruptDataError(what + ": " + (mem.first_error.empty() ? fallback : mem.first_error));
  };
  if (!tif) return libtiff_error("not a readable TIFF file");
  uint32_t w = 0, h = 0;
  uint16_t spp = 1, bps = 1, planar = PLANARCONFIG_CONTIG, photometric = 0;
  if (!TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &w) ||
      !TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &h)) {
    return libtiff_error("no image width or length tag");
  }
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bps);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_PLANARCONFIG, &planar);
  if (!TIFFGetField(tif.get(), TIFFTAG_PHOTOMETRIC, &photometric)) {
    photometric = spp >= 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK;
  }
  if (w == 0 || h == 0 || w > 65535 || h > 65535) {
    return ResourceLimitError(what + ": TIFF size " + std::to_string(w) + "x" + std::to_string(h) +
                              " is outside 1..65535");
  }
  if (TIFFIsTiled(tif.get())) return UnsupportedError(what + ": tiled TIFF");
  if (spp > 1 && planar != PLANARCONFIG_CONTIG) {
    return UnsupportedError(what + ": planar (separate) TIFF samples");
  }
  const bool gray = (spp == 1 || spp == 2) && (photometric == PHOTOMETRIC_MINISBLACK ||
                                               photometric == PHOTOMETRIC_MINISWHITE);
  const bool rgb = (spp == 3 || spp == 4) && photometric == PHOTOMETRIC_RGB;
  if (!(gray || rgb) || !(bps == 8 || (bps == 16 && spp == 1))) {
    return UnsupportedError(what + ": TIFF with " + std::to_string(spp) + " samples of " +
                            std::to_string(bps) + " bits, photometric " +
                            std::to_string(photometric) +
                            " (p25 reads 8-bit gray/RGB/RGBA and 16-bit gray)");
  }
  if (spp == 2) return UnsupportedError(what + ": gray+alpha TIFF");
  uint64_t samples = uint64_t(w) * h * spp;
  P25_RETURN_IF_ERROR(CheckLimit(samples * (bps / 8), limits.max_bytes, what + ": pixel bytes"));
  const tmsize_t line = TIFFScanlineSize(tif.get());
  if (line <= 0 || uint64_t(line) != uint64_t(w) * spp * (bps / 8)) {
    return libtiff_error("scanline size " + std::to_string(line) + " does not match the image");
  }
  TiffImage img;
  img.width = int(w);
  img.height = int(h);
  img.channels = spp;
  img.bit_depth = bps;
  std::vector<uint8_t> row(static_cast<size_t>(line));
  if (bps == 8) {
    img.u8.resize(size_t(samples));
  } else {
    img.u16.resize(size_t(samples));
  }
  for (uint32_t y = 0; y < h; ++y) {
    if (TIFFReadScanline(tif.get(), row.data(), y, 0) < 0) {
      return libtiff_error("cannot read row " + std::to_string(y));
    }
    if (bps == 8) {
      std::copy(row.begin(), row.end(), img.u8.begin() + ptrdiff_t(size_t(y) * size_t(line)));
    } else {
      std::memcpy(img.u16.data() + size_t(y) * w, row.data(), size_t(line));  // host order
    }
  }
  if (photometric == PHOTOMETRIC_MINISWHITE) {
    for (uint8_t& v : img.u8) v = uint8_t(255 - v);
    for (uint16_t& v : img.u16) v = uint16_t(65535 - v);
  }
  img.warnings = mem.warnings;
  return img;
}

StatusOr<TiffImage> ReadTiff(const std::string& path, const DecodeLimits& limits) {
  std::vector<uint8_t> bytes;
  P25_RETURN_IF_ERROR(ReadFileBytes(path, limits.max_input_bytes, &bytes));
  return DecodeTiff(bytes.data(), bytes.size(), path, limits);
}

Status WriteTiff(const std::string& path, const TiffImage& image) {
  const bool ok_shape = image.width > 0 && image.height > 0 &&
                        ((image.channels == 1 && (image.bit_depth == 8 || image.bit_depth == 16)) ||
                         (image.channels == 3 && image.bit_depth == 8));
  const size_t samples = size_t(image.width) * size_t(image.height) * size_t(image.channels);
  if (!ok_shape || (image.bit_depth == 8 ? image.u8.size() : image.u16.size()) != samples) {
    return InvalidArgumentError(path + ": cannot write a TIFF of this image shape");
  }
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  TIFF* t = TIFFOpen(tmp.c_str(), "w");
  if (t == nullptr) return IoError(tmp + ": cannot create");
  TIFFSetField(t, TIFFTAG_IMAGEWIDTH, uint32_t(image.width));
  TIFFSetField(t, TIFFTAG_IMAGELENGTH, uint32_t(image.height));
  TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, uint16_t(image.channels));
  TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, uint16_t(image.bit_depth));
  TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(t, TIFFTAG_PHOTOMETRIC,
               image.channels == 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
  TIFFSetField(t, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
  TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, uint32_t(1));
  const size_t row_samples = size_t(image.width) * size_t(image.channels);
  bool ok = true;
  for (int y = 0; y < image.height && ok; ++y) {
    void* row =
        image.bit_depth == 8
            ? static_cast<void*>(const_cast<uint8_t*>(&image.u8[size_t(y) * row_samples]))
            : static_cast<void*>(const_cast<uint16_t*>(&image.u16[size_t(y) * row_samples]));
    ok = TIFFWriteScanline(t, row, uint32_t(y), 0) >= 0;
  }
  TIFFClose(t);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return IoError(path + ": cannot write the TIFF");
  }
  return Status::Ok();
}

}  // namespace p25::capture
