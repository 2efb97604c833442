#pragma once
/// A vector with a fixed capacity stored inline: no heap allocation, cheap to copy. For the
/// per-hit values of the renderer (profile lobes) that are built for every shading point.
///
/// why raw storage: a profile holds 3 x 8 lobe slots and is built (and copied) at every
/// subsurface vertex of a textured material; value-initializing and copying every slot, used
/// or not, cost more than the lobes themselves. Only the first size() elements are ever
/// constructed, copied or read (T is trivially copyable and destructible).

#include <cstddef>
#include <cstring>
#include <initializer_list>
#include <new>
#include <type_traits>

#include "src/core/check.h"

namespace dermis {

template <class T, size_t N>
class FixedVector {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>,
                "FixedVector copies its elements as bytes");

 public:
  FixedVector() = default;
  FixedVector(std::initializer_list<T> init) {
    for (const T& v : init) push_back(v);
  }
  FixedVector(const FixedVector& o) : size_(o.size_) { std::memcpy(storage_, o.storage_, size_ * sizeof(T)); }
  FixedVector& operator=(const FixedVector& o) {
    if (this != &o) {
      size_ = o.size_;
      std::memcpy(storage_, o.storage_, size_ * sizeof(T));
    }
    return *this;
  }
  /// Appends; exceeding the capacity is an invariant violation (DERMIS_CHECK).
  void push_back(const T& v) {
    DERMIS_CHECK(size_ < N);
    ::new (static_cast<void*>(data() + size_)) T(v);
    ++size_;
  }
  /// Appends the element that `make()` returns, constructed in place (the prvalue's copy is
  /// elided). why: a push_back of a temporary assembled on the stack from narrow stores and
  /// read back as wide ones stalled store forwarding (ProfileSpec::build per textured point).
  template <class Make>
  T& push_back_made(Make&& make) {
    DERMIS_CHECK(size_ < N);
    T* p = ::new (static_cast<void*>(data() + size_)) T(make());
    ++size_;
    return *p;
  }
  void clear() { size_ = 0; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  static constexpr size_t capacity() { return N; }
  T& operator[](size_t i) { return data()[i]; }
  const T& operator[](size_t i) const { return data()[i]; }
  T* begin() { return data(); }
  T* end() { return data() + size_; }
  const T* begin() const { return data(); }
  const T* end() const { return data() + size_; }

 private:
  T* data() { return std::launder(reinterpret_cast<T*>(storage_)); }
  const T* data() const { return std::launder(reinterpret_cast<const T*>(storage_)); }
  alignas(T) unsigned char storage_[N * sizeof(T)];
  size_t size_ = 0;
};

}  // namespace dermis
