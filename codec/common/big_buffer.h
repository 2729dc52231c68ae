// Uninitialised scratch array for the decoder's large per-vertex / per-corner tables.
//
// Decoding a 2 M-vertex mesh touches a few hundred MB of scratch memory; with 4 KiB pages the
// kernel's page faults cost about a quarter of the decode time (measured with perf on igea_loop2).
// On Linux, buffers of 2 MiB or more are mapped anonymously and advised as transparent huge pages
// (zero-filled by the kernel, 512x fewer faults); elsewhere, or if mmap fails, plain new[].
// Contents are unspecified unless `zeroed` is requested. Not copyable.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <type_traits>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace p25::codec {

// Advises the 2 MiB-aligned interior of [p, p + bytes) as transparent huge pages (Linux; a no-op
// elsewhere and below 4 MiB). For storage that is allocated but not yet written, such as a large
// std::vector just reserved: its first touch then faults in 2 MiB pages, not 4 KiB ones.
inline void AdviseHugePages(void* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  if (p == nullptr || bytes < 2 * kHuge) return;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

// `v` resized to `n` default values, its storage advised as huge pages before it is written.
template <typename T>
void ResizeHuge(std::vector<T>& v, size_t n) {
  if (v.empty() && v.capacity() < n) {
    v.reserve(n);
    AdviseHugePages(v.data(), n * sizeof(T));
  }
  v.resize(n);
}

template <typename T>
class BigBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "BigBuffer holds plain values");

 public:
  BigBuffer() = default;
  explicit BigBuffer(size_t n, bool zeroed = false) { Reset(n, zeroed); }
  ~BigBuffer() { Free(); }
  BigBuffer(const BigBuffer&) = delete;
  BigBuffer& operator=(const BigBuffer&) = delete;
  BigBuffer(BigBuffer&& o) noexcept { *this = std::move(o); }
  BigBuffer& operator=(BigBuffer&& o) noexcept {
    if (this != &o) {
      Free();
      data_ = o.data_;
      size_ = o.size_;
      mapped_ = o.mapped_;
      o.data_ = nullptr;
      o.size_ = 0;
      o.mapped_ = false;
    }
    return *this;
  }

  void Reset(size_t n, bool zeroed = false) {
    Free();
    size_ = n;
    const size_t bytes = (n == 0 ? 1 : n) * sizeof(T);
#if defined(__linux__)
    if (bytes >= (size_t{2} << 20)) {
      void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p != MAP_FAILED) {
#if defined(MADV_HUGEPAGE)
        madvise(p, bytes, MADV_HUGEPAGE);
#endif
        data_ = static_cast<T*>(p);
        mapped_ = true;
        return;  // anonymous mappings are already zero
      }
    }
#endif
    data_ = static_cast<T*>(::operator new(bytes));
    if (zeroed) std::memset(static_cast<void*>(data_), 0, bytes);
  }

  T* data() { return data_; }
  const T* data() const { return data_; }
  size_t size() const { return size_; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }

 private:
  void Free() {
    if (data_ == nullptr) return;
#if defined(__linux__)
    if (mapped_) {
      munmap(data_, (size_ == 0 ? 1 : size_) * sizeof(T));
      data_ = nullptr;
      mapped_ = false;
      return;
    }
#endif
    ::operator delete(data_);
    data_ = nullptr;
  }

  T* data_ = nullptr;
  size_t size_ = 0;
  bool mapped_ = false;
};

}  // namespace p25::codec
