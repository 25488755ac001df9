#pragma once
// A minimal read-only view of contiguous elements (C++17 has no std::span).

#include <cassert>
#include <cstddef>
#include <vector>

namespace justask {

/// Non-owning view of `size()` elements of type T.
template <typename T>
class Span {
 public:
  Span() = default;
  Span(const T* data, size_t size) : data_(data), size_(size) {}
  Span(const std::vector<T>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](size_t i) const {
    assert(i < size_);
    return data_[i];
  }

 private:
  const T* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace justask
