#include "capture/sources/sequence_files.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace p25::capture {

StatusOr<std::vector<std::string>> ListFilesWithSuffix(const std::string& dir,
                                                       const std::string& suffix) {
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) {
    return IoError(dir + ": cannot read the folder (" + std::strerror(errno) + ")");
  }
  std::vector<std::string> names;
  while (dirent* e = readdir(d)) {
    std::string name = e->d_name;
    if (name.size() <= suffix.size() || name[0] == '.') continue;
    if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const std::string full = dir + "/" + name;
    struct stat st;
    if (stat(full.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    names.push_back(name);
  }
  closedir(d);
  std::sort(names.begin(), names.end());
  std::vector<std::string> paths;
  paths.reserve(names.size());
  for (const std::string& n : names) paths.push_back(dir + "/" + n);
  return paths;
}

bool IsDirectory(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

namespace {

bool Digits(const std::string& s, size_t pos, size_t n, int* value) {
  if (pos + n > s.size()) return false;
  int v = 0;
  for (size_t i = pos; i < pos + n; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    v = v * 10 + (s[i] - '0');
  }
  *value = v;
  return true;
}

// Days from 1970-01-01 to the civil date y-m-d (proleptic Gregorian).
int64_t DaysFromCivil(int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = unsigned(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + int64_t(doe) - 719468;
}

bool ParseGrabberMicros(const std::string& path, int64_t* micros) {
  const size_t slash = path.find_last_of('/');
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t p = base.find("frame_");
  if (p == std::string::npos) return false;
  const size_t s = p + 6;
  int year, month, day, hour, minute, second, micro;
  if (!Digits(base, s, 4, &year) || !Digits(base, s + 4, 2, &month) ||
      !Digits(base, s + 6, 2, &day) || s + 8 >= base.size() || base[s + 8] != 'T' ||
      !Digits(base, s + 9, 2, &hour) || !Digits(base, s + 11, 2, &minute) ||
      !Digits(base, s + 13, 2, &second) || s + 15 >= base.size() || base[s + 15] != '.' ||
      !Digits(base, s + 16, 6, &micro)) {
    return false;
  }
  if (month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 || second > 60) {
    return false;
  }
  const int64_t days = DaysFromCivil(year, unsigned(month), unsigned(day));
  *micros = (days * 86400 + hour * 3600 + minute * 60 + second) * int64_t(1000000) + micro;
  return true;
}

}  // namespace

bool ParseGrabberTimestamp(const std::string& path, double* seconds) {
  int64_t micros;
  if (!ParseGrabberMicros(path, &micros)) return false;
  *seconds = double(micros) * 1e-6;
  return true;
}

std::vector<double> SequenceTimestamps(const std::vector<std::string>& paths, bool* from_names) {
  std::vector<double> t(paths.size());
  std::vector<int64_t> micros(paths.size());
  bool ok = !paths.empty();
  for (size_t i = 0; i < paths.size() && ok; ++i) {
    ok = ParseGrabberMicros(paths[i], &micros[i]) && (i == 0 || micros[i] > micros[i - 1]);
  }
  if (ok) {
    // Relative to the first frame, so the clock starts at 0 like the 30 fps fallback; integer
    // microseconds keep the differences exact.
    for (size_t i = 0; i < t.size(); ++i) t[i] = double(micros[i] - micros[0]) * 1e-6;
  } else {
    for (size_t i = 0; i < t.size(); ++i) t[i] = double(i) / 30.0;
  }
  if (from_names != nullptr) *from_names = ok;
  return t;
}

FileSequenceSource::FileSequenceSource(std::string spec, std::vector<std::string> names,
                                       std::vector<double> times, SourceOptions options, int width,
                                       int height, Loader load, std::optional<Frame> first)
    : spec_(std::move(spec)),
      names_(std::move(names)),
      times_(std::move(times)),
      options_(std::move(options)),
      width_(width),
      height_(height),
      load_(std::move(load)),
      cached_(std::move(first)) {}

StatusOr<bool> FileSequenceSource::Next(Frame* frame) {
  if (next_ >= names_.size()) return false;
  if (options_.max_frames >= 0 && int64_t(next_) >= options_.max_frames) return false;
  Frame f;
  if (next_ == 0 && cached_) {
    f = std::move(*cached_);
    cached_.reset();
  } else {
    P25_ASSIGN_OR_RETURN(f, load_(next_));
  }
  if (f.width() != width_ || f.height() != height_) {
    return CorruptDataError(names_[next_] + ": frame is " + std::to_string(f.width()) + "x" +
                            std::to_string(f.height()) + ", the sequence's first is " +
                            std::to_string(width_) + "x" + std::to_string(height_));
  }
  f.index = int64_t(next_);
  f.timestamp = times_[next_];
  *frame = std::move(f);
  ++next_;
  return true;
}

std::string FileSequenceSource::Describe() const {
  return spec_ + " (" + std::to_string(names_.size()) + " frame" + (names_.size() == 1 ? "" : "s") +
         ", " + std::to_string(width_) + "x" + std::to_string(height_) + ")";
}

Status FileSequenceSource::Seek(int64_t index) {
  if (index < 0 || index >= int64_t(names_.size())) {
    return InvalidArgumentError(Describe() + ": seek to frame " + std::to_string(index) +
                                " outside 0.." + std::to_string(names_.size()) + "-1");
  }
  next_ = size_t(index);
  cached_.reset();
  return Status::Ok();
}

}  // namespace p25::capture
