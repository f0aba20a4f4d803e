// Deterministic scatter-add of per-element gradients computed in parallel: every fixed chunk of
// work appends (index, value) pairs to its own list and the lists are merged in chunk order, so
// the floating-point sums do not depend on the number of threads.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace gg::render_detail {

template <int N>
class GradientScatter {
 public:
  struct Entry {
    int index;
    std::array<double, N> g;
  };

  // Empties `chunks` lists, keeping their memory for the next iteration.
  void reset(std::size_t chunks) {
    if (lists_.size() < chunks) lists_.resize(chunks);
    for (std::size_t c = 0; c < chunks; ++c) lists_[c].clear();
    used_ = chunks;
  }
  void add(std::size_t chunk, int index, const std::array<double, N>& g) {
    lists_[chunk].push_back(Entry{index, g});
  }
  // Calls f(index, g) for every entry, chunk by chunk in order.
  template <typename Fn>
  void merge(Fn&& f) const {
    for (std::size_t c = 0; c < used_; ++c)
      for (const Entry& e : lists_[c]) f(e.index, e.g);
  }

 private:
  std::vector<std::vector<Entry>> lists_;
  std::size_t used_ = 0;
};

}  // namespace gg::render_detail
