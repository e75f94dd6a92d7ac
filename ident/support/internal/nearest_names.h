#pragma once

#include <algorithm>
#include <string>
#include <vector>

namespace ident {
namespace internal {

// Edits (insertions, deletions, substitutions; case ignored) from a to b.
inline int EditDistance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + !same});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// "; nearest: 'x', 'y', 'z'" with up to `count` names of `candidates`
// closest to `name` (by edit distance, then in their order), or "" when
// there are none.
inline std::string NearestNames(const std::string& name,
                                const std::vector<std::string>& candidates,
                                size_t count = 3) {
  std::vector<std::pair<int, size_t>> ranked;
  for (size_t k = 0; k < candidates.size(); ++k) {
    ranked.emplace_back(EditDistance(name, candidates[k]), k);
  }
  std::stable_sort(ranked.begin(), ranked.end());
  std::string out;
  for (size_t k = 0; k < std::min(count, ranked.size()); ++k) {
    out += (k == 0 ? "; nearest: '" : ", '") + candidates[ranked[k].second] +
           "'";
  }
  return out;
}

}  // namespace internal
}  // namespace ident
