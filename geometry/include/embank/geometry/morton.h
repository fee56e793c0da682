#pragma once
// Morton (Z-order) codes of lattice indices: the particle id order of sections. Sorting
// by the code of (i - i_min, j - j_min) puts particles that are close on the lattice close
// in memory (a 2^k x 2^k block of sites is contiguous), which is what the neighbour loops
// of the solver want; unlike row order, a particle's neighbours in the rows above and
// below are not a whole row width away.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace embank::geometry {

/// The bits of `v` spread to the even bit positions: b31..b0 -> 0 b31 0 b30 ... 0 b0.
constexpr std::uint64_t spread_bits(std::uint32_t v) {
  std::uint64_t x = v;
  x = (x | (x << 16)) & 0x0000ffff0000ffffULL;
  x = (x | (x << 8)) & 0x00ff00ff00ff00ffULL;
  x = (x | (x << 4)) & 0x0f0f0f0f0f0f0f0fULL;
  x = (x | (x << 2)) & 0x3333333333333333ULL;
  x = (x | (x << 1)) & 0x5555555555555555ULL;
  return x;
}

/// Z-order code of (u, v): the bits of u at even positions, those of v at odd positions,
/// so that the code increases with v first at every scale (row pairs, then column pairs).
constexpr std::uint64_t morton_code(std::uint32_t u, std::uint32_t v) {
  return spread_bits(u) | (spread_bits(v) << 1);
}

/// The permutation that sorts sites (i[k], j[k]) by the Morton code of
/// (i - min i, j - min j): order[rank] = k. Sites must be distinct and span less than
/// 2^32 indices in each direction. O(n log n).
std::vector<std::size_t> morton_order(const std::vector<std::int64_t>& i,
                                      const std::vector<std::int64_t>& j);

}  // namespace embank::geometry
