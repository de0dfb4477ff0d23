#pragma once
// Byte strings of the rank protocol: scalars in native byte order (every rank of a job
// runs the same binary), strings and arrays as a 64-bit length and their bytes. A
// reader throws std::runtime_error naming the field it could not read.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace fuzzyrl::trainer::distributed {

class ByteWriter {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const unsigned char*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  template <typename T>
  void put_array(const T* data, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(static_cast<std::uint64_t>(n));
    const auto* p = reinterpret_cast<const unsigned char*>(data);
    bytes_.insert(bytes_.end(), p, p + n * sizeof(T));
  }
  std::vector<unsigned char>& bytes() { return bytes_; }
  std::vector<unsigned char> take() { return std::move(bytes_); }

 private:
  std::vector<unsigned char> bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(const std::vector<unsigned char>& bytes) : p_(bytes.data()), end_(bytes.data() + bytes.size()) {}
  template <typename T>
  T get(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T), field);
    T value;
    std::memcpy(&value, p_, sizeof(T));
    p_ += sizeof(T);
    return value;
  }
  std::string get_string(const char* field) {
    const auto n = get<std::uint64_t>(field);
    need(n, field);
    std::string s(reinterpret_cast<const char*>(p_), static_cast<std::size_t>(n));
    p_ += n;
    return s;
  }
  template <typename T>
  void get_array(std::vector<T>& out, const char* field) {
    const auto n = get<std::uint64_t>(field);
    if (n > static_cast<std::uint64_t>(end_ - p_) / sizeof(T)) truncated(field);
    out.resize(static_cast<std::size_t>(n));
    if (!out.empty()) std::memcpy(out.data(), p_, out.size() * sizeof(T));  // data() may be null when empty
    p_ += out.size() * sizeof(T);
  }
  const unsigned char** cursor() { return &p_; }
  const unsigned char* end() const { return end_; }
  bool done() const { return p_ == end_; }

 private:
  void need(std::uint64_t n, const char* field) const {
    if (n > static_cast<std::uint64_t>(end_ - p_)) truncated(field);
  }
  [[noreturn]] static void truncated(const char* field) {
    throw std::runtime_error(std::string("rank message truncated at '") + field + "'");
  }
  const unsigned char* p_;
  const unsigned char* end_;
};

}  // namespace fuzzyrl::trainer::distributed
