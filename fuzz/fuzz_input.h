// The byte layout the structured fuzz targets read (and make_seeds writes): values are taken
// from the front of the input in order; a read past the end yields zeros, so that every input
// means something. Doubles are a one-byte selector, then (for kRaw) eight raw bytes, so that
// the fuzzer reaches NaN, infinities, huge, tiny and ordinary values equally easily.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace rgp_fuzz {

// If this fails, the fuzz target has found a bug: print what and abort (libFuzzer saves the
// input as crash-<sha1>).
#define RGP_FUZZ_CHECK(cond, what)                                                          \
  do {                                                                                      \
    if (!(cond)) {                                                                          \
      std::fprintf(stderr, "%s:%d: property violated: %s: %s\n", __FILE__, __LINE__, #cond, \
                   std::string(what).c_str());                                              \
      std::abort();                                                                         \
    }                                                                                       \
  } while (0)

enum DoubleKind : uint8_t {
  kRaw = 0,  ///< followed by 8 bytes, little-endian IEEE 754
  kNaN,      ///< quiet NaN
  kPosInf,   ///< +inf
  kNegInf,   ///< -inf
  kMax,      ///< DBL_MAX
  kLowest,   ///< -DBL_MAX
  kZero,     ///< +0
  kNegZero,  ///< -0
  kDenorm,   ///< smallest subnormal
  kSmall,    ///< followed by 1 byte: int8 / 16 (ordinary metres, radians, N m)
  kTenths,   ///< followed by 1 byte: uint8 / 10 (ordinary forces and times, 0..25.5)
  kHuge,     ///< 1e300
  kNumDoubleKinds
};

class Reader {
 public:
  Reader(const uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }

  uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }

  double f64() {
    switch (static_cast<DoubleKind>(u8() % kNumDoubleKinds)) {
      case kRaw: {
        // Little-endian: the first byte is the least significant.
        uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits |= static_cast<uint64_t>(u8()) << (8 * i);
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
      }
      case kNaN:
        return std::numeric_limits<double>::quiet_NaN();
      case kPosInf:
        return std::numeric_limits<double>::infinity();
      case kNegInf:
        return -std::numeric_limits<double>::infinity();
      case kMax:
        return std::numeric_limits<double>::max();
      case kLowest:
        return std::numeric_limits<double>::lowest();
      case kZero:
        return 0.0;
      case kNegZero:
        return -0.0;
      case kDenorm:
        return std::numeric_limits<double>::denorm_min();
      case kSmall:
        return static_cast<int8_t>(u8()) / 16.0;
      case kTenths:
        return u8() / 10.0;
      case kHuge:
      case kNumDoubleKinds:
        break;
    }
    return 1e300;
  }

  /// A string of up to 255 bytes (any bytes, NUL included): length byte, then the bytes.
  std::string str() {
    const std::size_t n = u8();
    std::string s;
    for (std::size_t i = 0; i < n && !empty(); ++i) s.push_back(static_cast<char>(u8()));
    return s;
  }

 private:
  const uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// The inverse of Reader, for make_seeds.
class Writer {
 public:
  void u8(uint8_t v) { bytes_.push_back(v); }
  void raw(double v) {
    u8(kRaw);
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof v);
    for (int i = 0; i < 8; ++i) u8(static_cast<uint8_t>(bits >> (8 * i)));
  }
  void kind(DoubleKind k) { u8(k); }
  void tenths(uint8_t v) {
    u8(kTenths);
    u8(v);
  }
  void str(const std::string& s) {
    u8(static_cast<uint8_t>(s.size()));
    for (char c : s) u8(static_cast<uint8_t>(c));
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

}  // namespace rgp_fuzz
