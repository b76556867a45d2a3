#pragma once
// The allocator of an image's pixels: std::allocator's, except that it can
// adopt memory someone else owns (a numpy array handed to the Python
// module), so that a fit reads the caller's pixels without copying them.
//
// Adopting: a vector constructed with n elements and an allocator made by
// Adopting(data, n, keep) gets `data` as its buffer; the elements are left
// as they are (construction inside the adopted range writes nothing), and
// `keep` holds the owner alive until the vector lets go of the buffer. A
// copy of such a vector owns its pixels (select_on_container_copy_construction
// gives a plain allocator). Writing into an adopting vector writes into the
// owner's memory: ctfit reads pixels after loading and never writes them.

#include <cstddef>
#include <memory>
#include <new>
#include <utility>

namespace ctfit {

template <typename T>
class PixelAllocator {
 public:
  using value_type = T;
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;
  using is_always_equal = std::false_type;

  PixelAllocator() noexcept = default;
  template <typename U>
  PixelAllocator(const PixelAllocator<U>&) noexcept {}  // a rebound allocator owns its memory

  // An allocator whose first allocation of `size` elements is `data`.
  static PixelAllocator Adopting(T* data, size_t size, std::shared_ptr<const void> keep) {
    PixelAllocator a;
    a.adopted_ = data;
    a.adopted_size_ = size;
    a.keep_ = std::move(keep);
    return a;
  }

  T* allocate(size_t n) {
    if (adopted_ != nullptr && n == adopted_size_ && !handed_out_) {
      handed_out_ = true;
      return adopted_;
    }
    return std::allocator<T>().allocate(n);
  }
  void deallocate(T* p, size_t n) noexcept {
    if (p == adopted_ && adopted_ != nullptr) return;  // the owner frees it (keep_ lets go)
    std::allocator<T>().deallocate(p, n);
  }

  // Value-initialises, as std::allocator does, except inside the adopted
  // buffer, whose values are the owner's pixels.
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    if constexpr (sizeof...(Args) == 0) {
      if (Adopts(p)) return;
    }
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  PixelAllocator select_on_container_copy_construction() const { return PixelAllocator(); }

  bool operator==(const PixelAllocator& other) const { return adopted_ == other.adopted_; }
  bool operator!=(const PixelAllocator& other) const { return !(*this == other); }

 private:
  template <typename U>
  bool Adopts(const U* p) const {
    const void* at = p;
    return adopted_ != nullptr && at >= static_cast<const void*>(adopted_) &&
           at < static_cast<const void*>(adopted_ + adopted_size_);
  }

  T* adopted_ = nullptr;
  size_t adopted_size_ = 0;
  bool handed_out_ = false;
  std::shared_ptr<const void> keep_;
};

}  // namespace ctfit
