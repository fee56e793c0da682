#include "embank/geometry/morton.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace embank::geometry {

std::vector<std::size_t> morton_order(const std::vector<std::int64_t>& i,
                                      const std::vector<std::int64_t>& j) {
  if (i.size() != j.size()) throw std::invalid_argument("morton_order: i and j differ in size");
  const std::size_t n = i.size();
  std::vector<std::size_t> order(n);
  if (n == 0) return order;
  const auto [i_lo, i_hi] = std::minmax_element(i.begin(), i.end());
  const auto [j_lo, j_hi] = std::minmax_element(j.begin(), j.end());
  constexpr std::int64_t kSpan = std::int64_t{1} << 32;
  if (*i_hi - *i_lo >= kSpan || *j_hi - *j_lo >= kSpan) {
    throw std::invalid_argument("morton_order: the sites span 2^32 lattice indices or more");
  }
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed(n);
  for (std::size_t k = 0; k < n; ++k) {
    keyed[k] = {morton_code(static_cast<std::uint32_t>(i[k] - *i_lo),
                            static_cast<std::uint32_t>(j[k] - *j_lo)),
                k};
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t k = 0; k < n; ++k) order[k] = keyed[k].second;
  return order;
}

}  // namespace embank::geometry
