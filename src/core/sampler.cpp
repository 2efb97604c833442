#include "src/core/sampler.h"

#include <array>

#include "src/core/hash.h"

namespace dermis {

namespace {

/// Dimensions 0-7 of Sobol's sequence: the generator matrices' columns from each dimension's
/// primitive polynomial (degree s, inner coefficients a as bits, most significant first) and
/// initial direction numbers m_1..m_s (S. Joe and F. Y. Kuo, "Constructing Sobol sequences
/// with better two-dimensional projections", SIAM J. Sci. Comput. 2008: dimensions 2-8 of
/// their table, dimension 1 being van der Corput's). Dimension 1's are the rows of Pascal's
/// triangle mod 2 (x + 1: each the previous one xor-ed with itself shifted right by one).
using Columns = std::array<std::array<uint32_t, 32>, 8>;
constexpr Columns make_columns() {
  struct Poly {
    int s;
    uint32_t a;
    uint32_t m[5];
  };
  const Poly polys[7] = {{1, 0, {1}}, {2, 1, {1, 3}}, {3, 1, {1, 3, 1}}, {3, 2, {1, 1, 1}}, {4, 1, {1, 1, 3, 3}},
                         {4, 4, {1, 3, 5, 13}}, {5, 2, {1, 1, 5, 5, 17}}};
  Columns v{};
  for (int k = 0; k < 32; ++k) v[0][k] = 1u << (31 - k);
  for (int d = 1; d < 8; ++d) {
    const Poly& p = polys[d - 1];
    uint64_t m[33] = {};
    for (int i = 1; i <= p.s; ++i) m[i] = p.m[i - 1];
    // m_i = 2 a_1 m_{i-1} ^ 4 a_2 m_{i-2} ^ ... ^ 2^s m_{i-s} ^ m_{i-s}
    for (int i = p.s + 1; i <= 32; ++i) {
      uint64_t x = m[i - p.s] ^ (m[i - p.s] << p.s);
      for (int k = 1; k < p.s; ++k)
        if ((p.a >> (p.s - 1 - k)) & 1u) x ^= m[i - k] << k;
      m[i] = x;
    }
    for (int i = 1; i <= 32; ++i) v[d][i - 1] = uint32_t(m[i] << (32 - i));
  }
  return v;
}
constexpr Columns kColumns = make_columns();

/// Dimension d's matrix applied a byte at a time, bit-reversed: entry [k][b] is the
/// reversed xor of the columns of the set bits of byte b at position k.
using ByteTable = std::array<std::array<uint32_t, 256>, 4>;
constexpr ByteTable make_bytes(int d) {
  ByteTable t{};
  for (int k = 0; k < 4; ++k)
    for (int b = 0; b < 256; ++b) {
      uint32_t r = 0;
      for (int j = 0; j < 8; ++j)
        if (b & (1 << j)) r ^= kColumns[size_t(d)][size_t(8 * k + j)];
      t[size_t(k)][size_t(b)] = sobol_dim0(r);
    }
  return t;
}
constexpr std::array<ByteTable, 8> make_reversed() {
  std::array<ByteTable, 8> t{};
  for (int d = 0; d < 8; ++d) t[size_t(d)] = make_bytes(d);
  return t;
}

using detail::scramble_reversed;
using detail::sobol_reversed;

}  // namespace

namespace detail {
// Constant-initialized: the inline raw_2d reads it with no static initialization order to
// depend on.
constexpr std::array<std::array<std::array<uint32_t, 256>, 4>, 8> kSobolReversed = make_reversed();
}  // namespace detail

uint32_t sobol_dim1(uint32_t i) { return sobol_dim(1, i); }

uint32_t sobol_dim(uint32_t d, uint32_t i) { return sobol_dim0(sobol_reversed(d, i)); }

uint32_t owen_scramble(uint32_t v, uint32_t seed) {
  // In bit-reversed order, an Owen scramble is any bijection in which bit k is flipped by
  // a function of bits 0..k-1 only. Multiplying by an even constant and xor-ing, adding,
  // and multiplying by an odd number all have that property; a hash-keyed chain of them
  // approximates nested uniform scrambling at a few instructions per call.
  return sobol_dim0(scramble_reversed(sobol_dim0(v), uint32_t(mix64(seed))));
}

Vec2 Sampler::extra_2d(uint32_t d, uint32_t k) const {
  uint64_t h = hash_values(pixel_key_, index_, d, k, 0x5eed);
  return {to_unit_float(uint32_t(h)), to_unit_float(uint32_t(h >> 32))};
}

uint64_t Sampler::hash_pixel(uint64_t seed, int px, int py) { return hash_values(seed, uint32_t(px), uint32_t(py)); }

PixelKeys::PixelKeys(uint64_t seed, int px, int py) : pixel_key_(Sampler::hash_pixel(seed, px, py)) {
  for (uint32_t d = 0; d < kMaxDims; ++d) compute(pixel_key_, d, &keys_[2 * d]);
}

void PixelKeys::compute(uint64_t pixel_key, uint32_t d, uint64_t out[2]) {
  out[0] = mix64(pixel_key + uint64_t(d) * 0x9e3779b97f4a7c15ULL);
  out[1] = mix64(out[0]);
}

Vec2 Sampler::shifted_2d(uint32_t d, uint32_t k) const {
  uint32_t x, y;
  raw_2d(d, x, y);
  if (k != 0) {
    // why no sample index in the key: the shift must be common to all of the pixel's
    // samples to keep their net a net.
    uint64_t h = hash_values(pixel_key_, d, k, 0x5a1f7u);
    x ^= uint32_t(h);
    y ^= uint32_t(h >> 32);
  }
  return {to_unit_float(x), to_unit_float(y)};
}

Vec2 Sampler::joint_2d(uint32_t d, uint32_t j, uint32_t k) const {
  if (j == 0) return shifted_2d(d, k);
  uint64_t local[2];
  const uint64_t* key = keys_of(d, local);
  // The index shuffle of pair d (raw_2d), so that this pair and pair d are one point of
  // the same net; the scrambles of dimensions 2j and 2j + 1 from keys of their own.
  uint32_t idx = shuffled_index(key);
  uint64_t s = mix64(key[1] + j);
  uint32_t x = sobol_dim0(scramble_reversed(sobol_reversed(2 * j, idx), uint32_t(s)));
  uint32_t y = sobol_dim0(scramble_reversed(sobol_reversed(2 * j + 1, idx), uint32_t(s >> 32)));
  if (k != 0) {
    uint64_t h = hash_values(pixel_key_, d, j, k, 0x10147u);
    x ^= uint32_t(h);
    y ^= uint32_t(h >> 32);
  }
  return {to_unit_float(x), to_unit_float(y)};
}

}  // namespace dermis
