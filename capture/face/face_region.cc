#include "capture/face/face_region.h"

#include <algorithm>
#include <cmath>

#ifdef P25_CAPTURE_HAVE_OPENCV
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#endif

namespace p25::capture {
namespace {

// Labels 4-connected depth regions; returns the label per pixel (-1 for no reading or too far)
// and the number of labels.
int LabelRegions(const Frame& frame, const HeadFinderOptions& o, std::vector<int>* labels) {
  const int w = frame.width(), h = frame.height();
  const std::vector<float>& d = frame.depth;
  labels->assign(frame.pixels(), -1);
  std::vector<int> stack;
  int next = 0;
  for (size_t s = 0; s < d.size(); ++s) {
    if (d[s] == 0 || d[s] > o.max_depth_m || (*labels)[s] >= 0) continue;
    (*labels)[s] = next;
    stack.assign(1, int(s));
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int u = i % w, v = i / w;
      const float z = d[i];
      const int nb[4][2] = {{u - 1, v}, {u + 1, v}, {u, v - 1}, {u, v + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[0] >= w || q[1] < 0 || q[1] >= h) continue;
        const int j = q[1] * w + q[0];
        if ((*labels)[j] >= 0 || d[j] == 0 || d[j] > o.max_depth_m) continue;
        if (std::fabs(d[j] - z) > o.jump_m + o.jump_rel * z) continue;
        (*labels)[j] = next;
        stack.push_back(j);
      }
    }
    ++next;
  }
  return next;
}

float Median(std::vector<float>* v) {
  if (v->empty()) return 0;
  auto mid = v->begin() + v->size() / 2;
  std::nth_element(v->begin(), mid, v->end());
  return *mid;
}

}  // namespace

double BoxIou(const Box& a, const Box& b) {
  if (a.empty() || b.empty()) return 0;
  const Box i{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1),
              std::min(a.y1, b.y1)};
  if (i.empty()) return 0;
  const double ai = double(i.width()) * i.height();
  return ai / (double(a.width()) * a.height() + double(b.width()) * b.height() - ai);
}

Box PadBox(const Box& box, int margin, int width, int height) {
  return Box{std::max(0, box.x0 - margin), std::max(0, box.y0 - margin),
             std::min(width - 1, box.x1 + margin), std::min(height - 1, box.y1 + margin)};
}

bool HaarAvailable() {
#ifdef P25_CAPTURE_HAVE_OPENCV
  return true;
#else
  return false;
#endif
}

StatusOr<std::vector<Box>> DetectFacesHaar(const Frame& frame, const HaarOptions& options,
                                           const Box& roi) {
#ifndef P25_CAPTURE_HAVE_OPENCV
  (void)frame;
  (void)options;
  (void)roi;
  return UnsupportedError("face detection: this build has no OpenCV (libopencv-objdetect-dev)");
#else
  P25_RETURN_IF_ERROR(frame.Validate("face detection"));
  if (!frame.has_rgb()) return InvalidArgumentError("face detection: the frame has no RGB");
  if (!(options.scale_factor > 1.0) || options.min_neighbors < 0 || options.min_size_px < 1 ||
      !(options.box_scale > 0)) {
    return InvalidArgumentError(
        "face detection: need scale_factor > 1, min_neighbors >= 0, min_size_px >= 1");
  }
  // Parsing a cascade takes tens of milliseconds: each file is loaded once per process, and the
  // classifiers are used under one lock (detectMultiScale is not documented as thread-safe).
  static std::mutex mu;
  static std::map<std::string, std::unique_ptr<cv::CascadeClassifier>> cache;
  std::lock_guard<std::mutex> lock(mu);
  try {
    std::unique_ptr<cv::CascadeClassifier>& slot = cache[options.cascade_path];
    if (!slot) {
      auto loaded = std::make_unique<cv::CascadeClassifier>();
      if (!loaded->load(options.cascade_path)) {
        cache.erase(options.cascade_path);
        return IoError("face detection: cannot load the cascade " + options.cascade_path);
      }
      slot = std::move(loaded);
    }
    cv::CascadeClassifier& cascade = *slot;
    const Box area = roi.empty() ? Box{0, 0, frame.width() - 1, frame.height() - 1}
                                 : PadBox(roi, 0, frame.width(), frame.height());
    if (area.empty()) return std::vector<Box>();
    cv::Mat rgb(frame.height(), frame.width(), CV_8UC3, const_cast<uint8_t*>(frame.rgb.data()));
    cv::Mat gray;
    cv::cvtColor(rgb(cv::Rect(area.x0, area.y0, area.width(), area.height())), gray,
                 cv::COLOR_RGB2GRAY);
    cv::equalizeHist(gray, gray);
    std::vector<cv::Rect> found;
    cascade.detectMultiScale(gray, found, options.scale_factor, options.min_neighbors, 0,
                             cv::Size(options.min_size_px, options.min_size_px));
    std::sort(found.begin(), found.end(),
              [](const cv::Rect& a, const cv::Rect& b) { return a.area() > b.area(); });
    std::vector<Box> out;
    for (const cv::Rect& r : found) {
      const double cx = area.x0 + r.x + 0.5 * r.width,
                   cy = area.y0 + r.y + 0.5 * r.height - 0.1 * r.height;
      const double hw = 0.5 * r.width * options.box_scale, hh = 0.5 * r.height * options.box_scale;
      Box b{int(std::floor(cx - hw)), int(std::floor(cy - hh)), int(std::ceil(cx + hw)),
            int(std::ceil(cy + hh))};
      out.push_back(PadBox(b, 0, frame.width(), frame.height()));
    }
    return out;
  } catch (const cv::Exception& e) {
    return IoError(std::string("face detection: OpenCV: ") + e.what());
  }
#endif
}

StatusOr<HeadRegion> FindHeadFromDepth(const Frame& frame, const HeadFinderOptions& o) {
  P25_RETURN_IF_ERROR(frame.Validate("head finder"));
  if (!(o.max_depth_m > 0) || !(o.jump_m >= 0) || !(o.jump_rel >= 0) || !(o.head_height_m > 0) ||
      !(o.head_width_m > 0) || !(o.min_region_area_m2 >= 0)) {
    return InvalidArgumentError("head finder: need positive depth, head sizes and jumps >= 0");
  }
  const int w = frame.width(), h = frame.height();
  const Intrinsics& k = frame.intrinsics;
  std::vector<int> labels;
  const int n = LabelRegions(frame, o, &labels);
  std::vector<double> area(n, 0.0), zsum(n, 0.0);
  std::vector<int64_t> count(n, 0);
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 0) continue;
    const double z = frame.depth[i];
    area[labels[i]] += z * z / (k.fx * k.fy);
    zsum[labels[i]] += z;
    ++count[labels[i]];
  }
  int best = -1;
  for (int l = 0; l < n; ++l) {
    if (area[l] < o.min_region_area_m2) continue;
    if (best < 0 || zsum[l] / count[l] < zsum[best] / count[best]) best = l;
  }
  if (best < 0) {
    return InvalidArgumentError("head finder: no depth region of at least " +
                                std::to_string(o.min_region_area_m2) + " m^2 within " +
                                std::to_string(o.max_depth_m) + " m");
  }
  HeadRegion out;
  out.mask.assign(frame.pixels(), 0);
  int top = h;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] != best) continue;
    out.mask[i] = 1;
    top = std::min(top, int(i / w));
  }
  // Head height in pixels from the depth of the region's top part; refined once with the depth
  // of the rows the first estimate covers.
  std::vector<float> zs;
  auto rows_depth = [&](int y0, int y1) {
    zs.clear();
    for (int v = y0; v <= std::min(y1, h - 1); ++v) {
      for (int u = 0; u < w; ++u) {
        if (out.mask[size_t(v) * w + u]) zs.push_back(frame.depth[size_t(v) * w + u]);
      }
    }
    return Median(&zs);
  };
  float z = rows_depth(top, top + 8);
  for (int iter = 0; iter < 2; ++iter) {
    const int hpx = std::max(1, int(std::lround(o.head_height_m * k.fy / z)));
    z = rows_depth(top, top + hpx - 1);
  }
  const int hpx = std::max(1, int(std::lround(o.head_height_m * k.fy / z)));
  const int bottom = std::min(h - 1, top + hpx - 1);
  // Columns: centre from the upper half of the head, extent of the region in the head rows,
  // clipped to head_width_m.
  std::vector<float> xs;
  int xmin = w, xmax = -1;
  for (int v = top; v <= bottom; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!out.mask[size_t(v) * w + u]) continue;
      if (v <= top + hpx / 2) xs.push_back(float(u));
      xmin = std::min(xmin, u);
      xmax = std::max(xmax, u);
    }
  }
  const float cx = Median(&xs);
  const int half = std::max(1, int(std::lround(0.5 * o.head_width_m * k.fx / z)));
  out.box = Box{std::max(xmin, int(cx) - half), top, std::min(xmax, int(cx) + half), bottom};
  out.depth_m = z;
  return out;
}

std::vector<uint8_t> RegionMaskInBox(const Frame& frame, const Box& box,
                                     const HeadFinderOptions& options) {
  std::vector<uint8_t> mask(frame.pixels(), 0);
  if (!frame.Validate("region mask").ok() || box.empty()) return mask;
  std::vector<int> labels;
  const int n = LabelRegions(frame, options, &labels);
  std::vector<int64_t> inside(n, 0);
  const int w = frame.width();
  for (int v = std::max(0, box.y0); v <= std::min(frame.height() - 1, box.y1); ++v) {
    for (int u = std::max(0, box.x0); u <= std::min(w - 1, box.x1); ++u) {
      const int l = labels[size_t(v) * w + u];
      if (l >= 0) ++inside[l];
    }
  }
  const auto it = std::max_element(inside.begin(), inside.end());
  if (it == inside.end() || *it == 0) return mask;
  const int best = int(it - inside.begin());
  for (int v = std::max(0, box.y0); v <= std::min(frame.height() - 1, box.y1); ++v) {
    for (int u = std::max(0, box.x0); u <= std::min(w - 1, box.x1); ++u) {
      mask[size_t(v) * w + u] = labels[size_t(v) * w + u] == best;
    }
  }
  return mask;
}

StatusOr<FaceRegion> FindFaceRegion(const Frame& frame, const FaceRegionOptions& options) {
  StatusOr<HeadRegion> head = FindHeadFromDepth(frame, options.head);
  if (options.haar.enabled && HaarAvailable() && frame.has_rgb()) {
    Box roi;  // empty: the whole frame
    if (options.haar.search_near_head && head.ok()) {
      roi = PadBox(head->box, std::max(head->box.width(), head->box.height()) / 2, frame.width(),
                   frame.height());
    }
    auto faces = DetectFacesHaar(frame, options.haar, roi);
    if (faces.ok() && !faces->empty()) return FaceRegion{faces->front(), "haar"};
  }
  if (!head.ok()) return head.status();
  return FaceRegion{head->box, "depth-head"};
}

}  // namespace p25::capture
