// capture/sources: OpenNI2 sources: a live device (`device`, `device:URI`) and a recording
// (`oni:PATH`, experimental).
//
// Live: opens the device, creates the depth stream (DEPTH_1_MM preferred, 640x480 @ 30 fps when
// offered) and the colour stream (RGB888 at the depth size when offered), turns mirroring off,
// registers depth to colour (IMAGE_REGISTRATION_DEPTH_TO_COLOR) when the device supports it and
// enables depth/colour frame sync. Intrinsics come from the stream's fields of view
// (f = (w/2) / tan(fov/2)), or the Kinect v1 defaults scaled to the width when the driver reports
// none. Timestamps are the depth frames' device clock (microseconds) relative to the first frame.
// Every wait has a timeout (SourceOptions has none: kOpenNiFrameTimeoutMs), so a stalled driver
// gives an error, never a hang.
//
// oni:PATH: the same through OpenNI2's OniFile driver, with PlaybackControl in step mode
// (setSpeed(-1)), repeat off; FrameCount() is the depth stream's frame count and Seek() uses
// PlaybackControl::seek. Experimental: Debian's OniFile driver delivers no frames from recordings
// made with the Dummy device (docs/capture/sources.md); Next() then fails after the timeout.
//
// OpenNI::initialize() is called once per process and never shut down (shutdown while another
// source's driver threads run is unsafe). Streams are stopped, then destroyed 200 ms later:
// OpenNI2's Dummy driver does not join its threads on stop() and destroying at once can crash.
#pragma once

#include <memory>
#include <string>

#include "base/status.h"
#include "capture/frame.h"

namespace p25::capture {

inline constexpr int kOpenNiFrameTimeoutMs = 2000;

// `uri` empty: the first device (openni::ANY_DEVICE). Errors (kIo) contain OpenNI's own text
// (OpenNI::getExtendedError(), e.g. "DeviceOpen using default: no devices found").
StatusOr<std::unique_ptr<FrameSource>> OpenOpenNiDevice(const std::string& uri,
                                                        const SourceOptions& options);

// An .oni recording. kIo naming the path for a missing or unreadable file (checked before OpenNI
// sees it) and with OpenNI's text when OpenNI refuses it.
StatusOr<std::unique_ptr<FrameSource>> OpenOniFile(const std::string& path,
                                                   const SourceOptions& options);

// Records `frames` frames of the device `uri` (depth and colour streams) to the .oni file `path`
// with openni::Recorder. Experimental helper for making test recordings (e.g. uri "Dummy").
Status RecordOni(const std::string& uri, const std::string& path, int frames);

}  // namespace p25::capture
