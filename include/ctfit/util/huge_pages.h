#pragma once
// Large arrays on transparent huge pages.
//
// A 24 MP photo needs arrays of hundreds of megabytes, and on virtual
// machines a page fault per 4 KiB page made first touches the slowest part
// of such a fit; 2 MiB pages take a fault each per 512 of them. Where the kernel's THP mode is
// "madvise" (Debian's default) a region must ask for them: reserve, advise, then fill.

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ctfit {

// Asks for huge pages over the 2 MiB-aligned part of [data, data + bytes);
// a hint: errors are ignored, and small regions are left alone.
inline void AdviseHugePages(const void* data, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  if (bytes < 4 * kHuge) return;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

// v->reserve(n), advised before anything touches it.
template <typename T, typename A>
void ReserveOnHugePages(std::vector<T, A>* v, size_t n) {
  v->reserve(n);
  AdviseHugePages(v->data(), n * sizeof(T));
}

// v->assign(n, value) on huge pages.
template <typename T, typename A>
void AssignOnHugePages(std::vector<T, A>* v, size_t n, const T& value) {
  v->clear();
  ReserveOnHugePages(v, n);
  v->assign(n, value);
}

}  // namespace ctfit
