#pragma once
/// A vector with a fixed capacity stored inline: no heap allocation, cheap to copy. For the
/// per-hit values of the renderer (profile lobes) that are built for every shading point.

#include <cstddef>
#include <initializer_list>

#include "src/core/check.h"

namespace dermis {

template <class T, size_t N>
class FixedVector {
 public:
  FixedVector() = default;
  FixedVector(std::initializer_list<T> init) {
    for (const T& v : init) push_back(v);
  }
  /// Appends; exceeding the capacity is an invariant violation (DERMIS_CHECK).
  void push_back(const T& v) {
    DERMIS_CHECK(size_ < N);
    data_[size_++] = v;
  }
  void clear() { size_ = 0; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  static constexpr size_t capacity() { return N; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

 private:
  T data_[N] = {};
  size_t size_ = 0;
};

}  // namespace dermis
