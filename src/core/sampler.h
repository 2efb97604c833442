#pragma once
/// Low-discrepancy sampler: Owen-scrambled Sobol' points in 2D pairs, padded across pairs
/// by a per-pair hashed shuffle of the sample index (Burley, "Practical Hash-based Owen
/// Scrambling", JCGT 2020). Every value depends only on (seed, pixel, sample index,
/// dimension), never on the thread or the order of work: renders are bit-identical at any
/// thread count.

#include <array>
#include <cstdint>

#include "src/core/vec.h"

namespace dermis {

/// Sobol' dimension 0 (van der Corput in base 2) of index i as a 32-bit fraction: the
/// bit reversal of i (its generator matrix is the identity).
constexpr uint32_t sobol_dim0(uint32_t i) {
  i = (i << 16) | (i >> 16);
  i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
  i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
  i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
  i = ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
  return i;
}
/// Sobol' dimension 1 (primitive polynomial x + 1) of index i as a 32-bit fraction.
uint32_t sobol_dim1(uint32_t i);
/// Sobol' dimension d (0 to 7) of index i as a 32-bit fraction (Joe and Kuo's primitive
/// polynomials and initial direction numbers for the first eight dimensions).
uint32_t sobol_dim(uint32_t d, uint32_t i);
/// Nested uniform (Owen) scramble of a 32-bit fraction keyed by `seed`: each bit is
/// flipped by a hash of the bits above it.
uint32_t owen_scramble(uint32_t v, uint32_t seed);

/// A 32-bit fraction as a float in [0,1). Truncated to 24 bits so that it is exact:
/// rounding to nearest could push a point across a stratum boundary.
inline float to_unit_float(uint32_t v) { return float(v >> 8) * 0x1p-24f; }

namespace detail {
/// Sobol' dimensions 0-7 a byte at a time, bit-reversed (sampler.cpp): entry [d][k][b] is
/// the reversed xor of dimension d's direction numbers of the set bits of byte b at k.
extern const std::array<std::array<std::array<uint32_t, 256>, 4>, 8> kSobolReversed;
/// Nested scramble in the bit-reversed domain (bit k flipped by a function of bits 0..k-1
/// only), keyed by an already well-mixed seed.
inline uint32_t scramble_reversed(uint32_t x, uint32_t s) {
  x += s;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x *= (s >> 7) | 1u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}
/// Sobol' dimension d of index i, bit-reversed (its scrambling domain).
inline uint32_t sobol_reversed(uint32_t d, uint32_t i) {
  const auto& t = kSobolReversed[d];
  return t[0][i & 0xffu] ^ t[1][(i >> 8) & 0xffu] ^ t[2][(i >> 16) & 0xffu] ^ t[3][i >> 24];
}
}  // namespace detail

/// The per-dimension scrambling keys of one pixel, computed once and shared by all of the
/// pixel's samples (the keys do not depend on the sample index).
class PixelKeys {
 public:
  static constexpr uint32_t kMaxDims = 64;
  PixelKeys(uint64_t seed, int px, int py);
  uint64_t pixel_key() const { return pixel_key_; }
  /// Keys of dimension pair d (d < kMaxDims).
  const uint64_t* keys(uint32_t d) const { return &keys_[2 * d]; }
  /// The keys of pair d for pixels without a cache.
  static void compute(uint64_t pixel_key, uint32_t d, uint64_t out[2]);

 private:
  uint64_t pixel_key_;
  uint64_t keys_[2 * kMaxDims];
};

class Sampler {
 public:
  Sampler(uint64_t seed, int px, int py, uint32_t sample_index)
      : pixel_key_(hash_pixel(seed, px, py)), index_(sample_index), rev_index_(sobol_dim0(sample_index)) {}
  /// Same values as the constructor above for that pixel, with the keys precomputed.
  Sampler(const PixelKeys& keys, uint32_t sample_index)
      : pixel_key_(keys.pixel_key()), index_(sample_index), rev_index_(sobol_dim0(sample_index)), cache_(&keys) {}

  /// The next dimension pair in [0,1)^2.
  Vec2 next_2d() {
    uint32_t x, y;
    raw_2d(dim_++, x, y);
    return {to_unit_float(x), to_unit_float(y)};
  }
  /// The next single dimension in [0,1) (uses the first of a fresh pair).
  float next_1d() { return next_2d().x; }
  /// Jump to a fixed dimension so that a path's later bounces use the same dimensions
  /// whatever the earlier ones consumed.
  void set_dimension(uint32_t d) { dim_ = d; }
  /// A hashed (not low-discrepancy) pair for the k-th extra use of dimension pair `d`, e.g.
  /// the light sample of the k-th probe hit: depends only on (seed, pixel, sample, d, k).
  Vec2 extra_2d(uint32_t d, uint32_t k) const;
  /// The low-discrepancy pair of dimension `d` (as set_dimension(d); next_2d(), without
  /// moving the current dimension) xor-ed with a key of (seed, pixel, d, k) that is the same
  /// for every sample of the pixel; k = 0 is the plain pair. A digital shift of an
  /// Owen-scrambled (0,2)-sequence is another one, so the k-th copy stays stratified over the
  /// pixel's samples (unlike extra_2d) while the copies differ from each other: for k uses of
  /// one decision per sample, e.g. the light sample of the k-th probe hit.
  Vec2 shifted_2d(uint32_t d, uint32_t k) const;
  /// Pair j (0 to 3) of an 8D Owen-scrambled Sobol' point whose first pair is pair d:
  /// j = 0 is shifted_2d(d, k) itself, j = 1, 2 and 3 are Sobol' dimensions 2-3, 4-5 and
  /// 6-7 of the same shuffled index, each dimension with its own scramble, shifted for
  /// k != 0 by a key common to the pixel's samples as shifted_2d is. For decisions that
  /// multiply, e.g. a subsurface probe and the light sample at its exit: pairs padded
  /// independently stratify each decision alone, while their product's interaction
  /// converges as plain Monte Carlo; as one net the interaction is stratified too.
  Vec2 joint_2d(uint32_t d, uint32_t j, uint32_t k) const;
  uint32_t dimension() const { return dim_; }

 private:
  friend class PixelKeys;
  static uint64_t hash_pixel(uint64_t seed, int px, int py);
  /// Dimension pair d of this sample as 32-bit fractions (inline: the integrator draws
  /// dozens per path).
  void raw_2d(uint32_t d, uint32_t& x, uint32_t& y) const {
    uint64_t local[2];
    const uint64_t* key = keys_of(d, local);
    // Scramble each coordinate in its own reversed domain: for x (dimension 0, the bit
    // reversal of the index) that is the shuffled index itself; for y the reversed
    // dimension-1 matrix.
    uint32_t idx = shuffled_index(key);
    x = sobol_dim0(detail::scramble_reversed(idx, uint32_t(key[0] >> 32)));
    y = sobol_dim0(detail::scramble_reversed(detail::sobol_reversed(1, idx), uint32_t(key[1])));
  }
  /// The scrambling keys of pair d (the pixel's cache, or computed into `local`).
  const uint64_t* keys_of(uint32_t d, uint64_t local[2]) const {
    if (cache_ && d < PixelKeys::kMaxDims) [[likely]]
      return cache_->keys(d);
    PixelKeys::compute(pixel_key_, d, local);
    return local;
  }
  /// The sample index shuffled for the pair with keys `key` (decorrelates the pairs): a
  /// nested scramble of the index read as an integer, i.e. in the reversed domain of its
  /// bit-reversal. For the first 2^m indices the high bits change by a common constant (a
  /// digital shift of the net) and the low bits are permuted, so each prefix stays a net.
  uint32_t shuffled_index(const uint64_t* key) const {
    return sobol_dim0(detail::scramble_reversed(rev_index_, uint32_t(key[0])));
  }
  uint64_t pixel_key_;
  uint32_t index_;
  uint32_t rev_index_;  ///< bit-reversed sample index
  uint32_t dim_ = 0;
  const PixelKeys* cache_ = nullptr;
};


/// Small counter-based generator for tests and non-image randomness (PCG32).
class Pcg32 {
 public:
  explicit Pcg32(uint64_t seed, uint64_t stream = 1) {
    inc_ = (stream << 1u) | 1u;
    state_ = 0;
    next();
    state_ += seed;
    next();
  }
  uint32_t next() {
    uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
  }
  float uniform() { return to_unit_float(next()); }
  double uniform_double() { return (double(next() >> 5) * 67108864.0 + double(next() >> 6)) / 9007199254740992.0; }

 private:
  uint64_t state_, inc_;
};

}  // namespace dermis
