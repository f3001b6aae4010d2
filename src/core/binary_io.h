// Little binary writer/reader for checkpoint sections (native endianness; checkpoints are for the
// machine that wrote them or its twins). Reads are bounds-checked and name what is truncated.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "core/error.h"

namespace caerl {

class BinaryWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    out_ += s;
  }
  const std::string& str() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class BinaryReader {
 public:
  BinaryReader(const std::string& data, std::string what) : data_(data), what_(std::move(what)) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    CAERL_CHECK(sizeof(T) <= data_.size() - pos_, what_, ": data is truncated");
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    // a length field is checked against the bytes left before anything is allocated (pos_ + n
    // could wrap around)
    CAERL_CHECK(n <= data_.size() - pos_, what_, ": a length field (", n, " bytes) is longer than the ",
                data_.size() - pos_, " bytes left: the data is truncated or corrupt");
    std::string s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  bool done() const { return pos_ == data_.size(); }

 private:
  const std::string& data_;
  std::string what_;
  std::size_t pos_ = 0;
};

// FNV-1a, 64 bit
inline std::uint64_t fnv1a(const char* p, std::size_t n, std::uint64_t h = 0xCBF29CE484222325ULL) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 0x100000001B3ULL;
  }
  return h;
}

}  // namespace caerl
