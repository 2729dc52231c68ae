#include "capture/sources/openni_source.h"

#include <OpenNI.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>

// Sanitizer builds: OpenNI2 and its drivers keep allocations until OpenNI::shutdown(), which p25
// never calls (see the header), so LeakSanitizer would report them at exit in every program that
// opened a source. They are suppressed here, by library, for all programs linking this file;
// p25's own allocations are still checked.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define P25_OPENNI_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define P25_OPENNI_ASAN 1
#endif
#ifdef P25_OPENNI_ASAN
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOpenNI2.so\nleak:libDummyDevice.so\nleak:libOniFile.so\nleak:libPS1080.so\n"
         "leak:libPSLink.so\n";
}
#endif

namespace p25::capture {
namespace {

std::string OniText() {
  const char* e = openni::OpenNI::getExtendedError();
  return e != nullptr && *e ? std::string(e) : std::string("no details from OpenNI");
}

Status InitializeOnce() {
  static std::once_flag once;
  static openni::Status rc = openni::STATUS_OK;
  static std::string text;
  std::call_once(once, [] {
    rc = openni::OpenNI::initialize();
    if (rc != openni::STATUS_OK) text = OniText();
  });
  if (rc != openni::STATUS_OK) {
    return IoError("OpenNI2 initialize failed (status " + std::to_string(int(rc)) + "): " + text);
  }
  return Status::Ok();
}

// Stops the streams and waits for the driver threads (the Dummy driver's stop() does not join).
void StopStreams(openni::VideoStream* streams[], int n) {
  bool any = false;
  for (int i = 0; i < n; ++i) {
    if (streams[i]->isValid()) {
      streams[i]->stop();
      any = true;
    }
  }
  if (any) std::this_thread::sleep_for(std::chrono::milliseconds(200));
}

void StopAndDestroy(openni::VideoStream* streams[], int n) {
  StopStreams(streams, n);
  for (int i = 0; i < n; ++i) {
    if (streams[i]->isValid()) streams[i]->destroy();
  }
}

// Picks a mode of `stream` with one of `formats`, preferring width x height @ 30 fps.
bool PickMode(openni::VideoStream& stream, std::initializer_list<openni::PixelFormat> formats,
              int width, int height, openni::VideoMode* out) {
  const openni::Array<openni::VideoMode>& modes = stream.getSensorInfo().getSupportedVideoModes();
  int best = -1, best_score = -1;
  for (int i = 0; i < modes.getSize(); ++i) {
    const openni::VideoMode& m = modes[i];
    int rank = 0;
    bool format_ok = false;
    for (openni::PixelFormat f : formats) {
      if (m.getPixelFormat() == f) {
        format_ok = true;
        break;
      }
      ++rank;
    }
    if (!format_ok) continue;
    const int score = (m.getResolutionX() == width && m.getResolutionY() == height ? 100 : 0) +
                      (m.getFps() == 30 ? 10 : 0) + (5 - rank);
    if (score > best_score) best_score = score, best = i;
  }
  if (best < 0) return false;
  *out = modes[best];
  return true;
}

class OpenNiSource : public FrameSource {
 public:
  OpenNiSource(std::string spec, SourceOptions options)
      : spec_(std::move(spec)), options_(options) {}

  ~OpenNiSource() override {
    openni::VideoStream* s[2] = {&depth_, &colour_};
    StopAndDestroy(s, 2);
    if (device_.isValid()) device_.close();
  }

  Status Open(const char* uri) {
    P25_RETURN_IF_ERROR(InitializeOnce());
    openni::Status rc = device_.open(uri);
    if (rc != openni::STATUS_OK) {
      return IoError(spec_ + ": OpenNI2 cannot open the device (status " + std::to_string(int(rc)) +
                     "): " + OniText());
    }
    is_file_ = device_.isFile();
    if (!device_.hasSensor(openni::SENSOR_DEPTH)) {
      return UnsupportedError(spec_ + ": the device has no depth sensor");
    }
    if (depth_.create(device_, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
      return IoError(spec_ + ": cannot create the depth stream: " + OniText());
    }
    openni::VideoMode mode;
    if (!is_file_) {
      if (!PickMode(depth_, {openni::PIXEL_FORMAT_DEPTH_1_MM, openni::PIXEL_FORMAT_DEPTH_100_UM},
                    640, 480, &mode)) {
        return UnsupportedError(spec_ +
                                ": the depth sensor offers no DEPTH_1_MM or DEPTH_100_UM mode");
      }
      depth_.setVideoMode(mode);  // a refusal leaves the default mode, checked per frame
    }
    const openni::VideoMode depth_mode = depth_.getVideoMode();
    if (device_.hasSensor(openni::SENSOR_COLOR) &&
        colour_.create(device_, openni::SENSOR_COLOR) == openni::STATUS_OK) {
      if (!is_file_ && PickMode(colour_, {openni::PIXEL_FORMAT_RGB888}, depth_mode.getResolutionX(),
                                depth_mode.getResolutionY(), &mode)) {
        colour_.setVideoMode(mode);
      }
    }
    if (!is_file_) {
      depth_.setMirroringEnabled(false);
      if (colour_.isValid()) colour_.setMirroringEnabled(false);
      if (colour_.isValid() &&
          device_.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) {
        registered_ = device_.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) ==
                      openni::STATUS_OK;
      }
      if (colour_.isValid()) device_.setDepthColorSyncEnabled(true);
    } else if (openni::PlaybackControl* pc = device_.getPlaybackControl()) {
      pc->setRepeatEnabled(false);
      pc->setSpeed(-1.0f);  // step mode: one frame per read
      frame_count_ = pc->getNumberOfFrames(depth_);
    }
    if (depth_.start() != openni::STATUS_OK) {
      return IoError(spec_ + ": cannot start the depth stream: " + OniText());
    }
    if (colour_.isValid() && colour_.start() != openni::STATUS_OK) {
      return IoError(spec_ + ": cannot start the colour stream: " + OniText());
    }
    width_ = depth_.getVideoMode().getResolutionX();
    height_ = depth_.getVideoMode().getResolutionY();
    return Status::Ok();
  }

  StatusOr<bool> Next(Frame* frame) override {
    if (options_.max_frames >= 0 && delivered_ >= options_.max_frames) return false;
    if (is_file_ && frame_count_ > 0 && next_index_ >= frame_count_) return false;
    openni::VideoFrameRef d, c;
    P25_RETURN_IF_ERROR(Read(&depth_, "depth", &d));
    if (colour_.isValid()) P25_RETURN_IF_ERROR(Read(&colour_, "colour", &c));
    const int w = d.getWidth(), h = d.getHeight();
    if (w < 1 || h < 1 || w > kMaxFrameSide || h > kMaxFrameSide ||
        d.getDataSize() < int(size_t(w) * size_t(h) * 2)) {
      return CorruptDataError(spec_ + ": depth frame " + std::to_string(w) + "x" +
                              std::to_string(h) + " with " + std::to_string(d.getDataSize()) +
                              " bytes");
    }
    double scale;
    switch (d.getVideoMode().getPixelFormat()) {
      case openni::PIXEL_FORMAT_DEPTH_1_MM:
        scale = 0.001;
        break;
      case openni::PIXEL_FORMAT_DEPTH_100_UM:
        scale = 0.0001;
        break;
      default:
        return UnsupportedError(spec_ + ": depth pixel format " +
                                std::to_string(int(d.getVideoMode().getPixelFormat())));
    }
    Frame f;
    f.intrinsics = IntrinsicsFor(w, h);
    const size_t n = f.pixels();
    f.depth.resize(n);
    const int stride = d.getStrideInBytes() >= w * 2 ? d.getStrideInBytes() : w * 2;
    if (d.getDataSize() < int(size_t(stride) * size_t(h - 1) + size_t(w) * 2)) {
      return CorruptDataError(spec_ + ": depth frame stride " + std::to_string(stride) +
                              " exceeds its " + std::to_string(d.getDataSize()) + " bytes");
    }
    const uint8_t* base = static_cast<const uint8_t*>(d.getData());
    for (int v = 0; v < h; ++v) {
      const uint8_t* row = base + size_t(v) * size_t(stride);
      for (int u = 0; u < w; ++u) {
        uint16_t z;
        std::memcpy(&z, row + 2 * u, 2);
        f.depth[size_t(v) * size_t(w) + size_t(u)] = float(z * scale);
      }
    }
    if (c.isValid()) {
      if (c.getWidth() != w || c.getHeight() != h) {
        return UnsupportedError(spec_ + ": colour frame " + std::to_string(c.getWidth()) + "x" +
                                std::to_string(c.getHeight()) + " differs from depth " +
                                std::to_string(w) + "x" + std::to_string(h));
      }
      if (c.getVideoMode().getPixelFormat() != openni::PIXEL_FORMAT_RGB888) {
        return UnsupportedError(spec_ + ": colour pixel format " +
                                std::to_string(int(c.getVideoMode().getPixelFormat())) +
                                " (p25 reads RGB888)");
      }
      const int cs = c.getStrideInBytes() >= w * 3 ? c.getStrideInBytes() : w * 3;
      if (c.getDataSize() < int(size_t(cs) * size_t(h - 1) + size_t(w) * 3)) {
        return CorruptDataError(spec_ + ": colour frame has " + std::to_string(c.getDataSize()) +
                                " bytes");
      }
      f.rgb.resize(3 * n);
      const uint8_t* cb = static_cast<const uint8_t*>(c.getData());
      for (int v = 0; v < h; ++v) {
        std::memcpy(&f.rgb[3 * size_t(v) * size_t(w)], cb + size_t(v) * size_t(cs), 3 * size_t(w));
      }
    }
    const uint64_t ts = d.getTimestamp();
    if (delivered_ == 0) first_timestamp_ = ts;
    f.timestamp = double(int64_t(ts - first_timestamp_)) * 1e-6;
    f.index = is_file_ ? int64_t(d.getFrameIndex()) : delivered_;
    P25_RETURN_IF_ERROR(f.Validate(spec_));
    *frame = std::move(f);
    ++delivered_;
    ++next_index_;
    return true;
  }

  std::string Describe() const override {
    return spec_ + " (" + (is_file_ ? std::to_string(frame_count_) + " frames, " : "live, ") +
           std::to_string(width_) + "x" + std::to_string(height_) +
           (colour_.isValid() ? " depth+colour" : " depth only") +
           (registered_ ? ", registered" : "") + ")";
  }

  int64_t FrameCount() const override { return is_file_ ? frame_count_ : -1; }

  Status Seek(int64_t index) override {
    if (!is_file_) return FrameSource::Seek(index);
    openni::PlaybackControl* pc = device_.getPlaybackControl();
    if (pc == nullptr || index < 0 || (frame_count_ > 0 && index >= frame_count_)) {
      return InvalidArgumentError(Describe() + ": cannot seek to frame " + std::to_string(index));
    }
    if (pc->seek(depth_, int(index)) != openni::STATUS_OK) {
      return IoError(Describe() + ": seek to frame " + std::to_string(index) +
                     " failed: " + OniText());
    }
    next_index_ = index;
    return Status::Ok();
  }

 private:
  Status Read(openni::VideoStream* stream, const char* what, openni::VideoFrameRef* out) {
    int ready = -1;
    openni::VideoStream* streams[1] = {stream};
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, kOpenNiFrameTimeoutMs) !=
        openni::STATUS_OK) {
      return IoError(spec_ + ": no " + what + " frame within " +
                     std::to_string(kOpenNiFrameTimeoutMs) + " ms: " + OniText());
    }
    if (stream->readFrame(out) != openni::STATUS_OK || !out->isValid()) {
      return IoError(spec_ + ": reading a " + what + " frame failed: " + OniText());
    }
    return Status::Ok();
  }

  Intrinsics IntrinsicsFor(int w, int h) const {
    const openni::VideoStream& s = registered_ && colour_.isValid() ? colour_ : depth_;
    const double hfov = s.getHorizontalFieldOfView(), vfov = s.getVerticalFieldOfView();
    Intrinsics k;
    k.width = w;
    k.height = h;
    k.cx = (w - 1) / 2.0;
    k.cy = (h - 1) / 2.0;
    if (hfov > 0.1 && hfov < 3.0 && vfov > 0.1 && vfov < 3.0) {
      k.fx = (w / 2.0) / std::tan(hfov / 2);
      k.fy = (h / 2.0) / std::tan(vfov / 2);
    } else {
      k.fx = k.fy = 525.0 * w / 640.0;
    }
    if (!k.Validate("openni").ok()) k.fx = k.fy = 525.0 * w / 640.0;
    return k;
  }

  std::string spec_;
  SourceOptions options_;
  mutable openni::Device device_;
  openni::VideoStream depth_, colour_;
  bool is_file_ = false, registered_ = false;
  int width_ = 0, height_ = 0;
  int64_t frame_count_ = -1, delivered_ = 0, next_index_ = 0;
  uint64_t first_timestamp_ = 0;
};

}  // namespace

StatusOr<std::unique_ptr<FrameSource>> OpenOpenNiDevice(const std::string& uri,
                                                        const SourceOptions& options) {
  const std::string spec = uri.empty() ? "device" : "device:" + uri;
  auto source = std::make_unique<OpenNiSource>(spec, options);
  P25_RETURN_IF_ERROR(source->Open(uri.empty() ? openni::ANY_DEVICE : uri.c_str()));
  return std::unique_ptr<FrameSource>(std::move(source));
}

StatusOr<std::unique_ptr<FrameSource>> OpenOniFile(const std::string& path,
                                                   const SourceOptions& options) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    return IoError("oni:" + path + ": no such recording file");
  }
  auto source = std::make_unique<OpenNiSource>("oni:" + path, options);
  P25_RETURN_IF_ERROR(source->Open(path.c_str()));
  return std::unique_ptr<FrameSource>(std::move(source));
}

Status RecordOni(const std::string& uri, const std::string& path, int frames) {
  P25_RETURN_IF_ERROR(InitializeOnce());
  openni::Device device;
  if (device.open(uri.c_str()) != openni::STATUS_OK) {
    return IoError("device:" + uri + ": OpenNI2 cannot open the device: " + OniText());
  }
  openni::VideoStream depth, colour;
  openni::VideoStream* streams[2] = {&depth, &colour};
  Status status;
  openni::Recorder recorder;
  if (depth.create(device, openni::SENSOR_DEPTH) != openni::STATUS_OK ||
      depth.start() != openni::STATUS_OK) {
    status = IoError("device:" + uri + ": cannot start the depth stream: " + OniText());
  } else {
    if (device.hasSensor(openni::SENSOR_COLOR) &&
        colour.create(device, openni::SENSOR_COLOR) == openni::STATUS_OK) {
      colour.start();
    }
    if (recorder.create(path.c_str()) != openni::STATUS_OK ||
        recorder.attach(depth, false) != openni::STATUS_OK ||
        (colour.isValid() && recorder.attach(colour, true) != openni::STATUS_OK) ||
        recorder.start() != openni::STATUS_OK) {
      status = IoError(path + ": openni::Recorder cannot record: " + OniText());
    } else {
      for (int i = 0; i < frames && status.ok(); ++i) {
        openni::VideoFrameRef f;
        int ready = -1;
        openni::VideoStream* d[1] = {&depth};
        if (openni::OpenNI::waitForAnyStream(d, 1, &ready, kOpenNiFrameTimeoutMs) !=
                openni::STATUS_OK ||
            depth.readFrame(&f) != openni::STATUS_OK) {
          status = IoError("device:" + uri + ": no depth frame while recording: " + OniText());
        }
      }
      recorder.stop();
    }
    // The streams stop before the recorder goes: Recorder::destroy() while a driver thread is
    // still delivering a frame to the recorder deadlocks inside OpenNI2 (two locks taken in
    // opposite orders; seen under load, one run in five).
    StopStreams(streams, 2);
    recorder.destroy();
  }
  StopAndDestroy(streams, 2);
  device.close();
  return status;
}

}  // namespace p25::capture
