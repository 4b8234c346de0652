#pragma once
#include <random>

namespace motion_search {

// Sequential draws: each pick chooses among the remaining features with probability proportional
// to their weight (exactly "drawn with probability proportional to the part's confidence").
template <typename Rng>
void weighted_sample_without_replacement(std::vector<int>& out, std::span<const float> weights, int m, Rng& rng) {
  out.clear();
  std::vector<float> w(weights.begin(), weights.end());
  double total = 0;
  for (float x : w) total += x > 0 ? x : 0;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < m && total > 1e-12; ++k) {
    double r = u(rng) * total, acc = 0;
    int pick = -1;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (w[i] <= 0) continue;
      acc += w[i];
      pick = int(i);
      if (acc >= r) break;
    }
    if (pick < 0) break;
    out.push_back(pick);
    total -= w[std::size_t(pick)];
    w[std::size_t(pick)] = 0;
  }
}

}  // namespace motion_search
