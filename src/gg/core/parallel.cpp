#include "gg/core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <memory>

namespace gg {
namespace {
std::unique_ptr<tbb::global_control> g_control;
int g_threads = 0;
}  // namespace

void set_num_threads(int n) {
  g_control.reset();
  g_threads = n;
  if (n > 0) {
    g_control =
        std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, n);
  }
}

int num_threads() {
  return g_threads > 0 ? g_threads : static_cast<int>(tbb::info::default_concurrency());
}

void run_with_threads(int n, const std::function<void()>& fn) {
  tbb::task_arena arena(std::max(n, 1), 1);
  arena.execute(fn);
}

void parallel_for(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body,
                  std::size_t grain) {
  if (n == 0) return;
  if (n <= grain || num_threads() == 1 || tbb::this_task_arena::max_concurrency() == 1) {
    body(0, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

void parallel_invoke(const std::function<void()>& a, const std::function<void()>& b) {
  if (num_threads() == 1 || tbb::this_task_arena::max_concurrency() == 1) {
    a();
    b();
    return;
  }
  tbb::parallel_invoke(a, b);
}

std::size_t num_chunks(std::size_t n, std::size_t chunk) { return (n + chunk - 1) / chunk; }

void parallel_chunks(std::size_t n, std::size_t chunk,
                     const std::function<void(std::size_t, std::size_t, std::size_t)>& body) {
  const std::size_t nc = num_chunks(n, chunk);
  auto run = [&](std::size_t c) { body(c, c * chunk, std::min(n, (c + 1) * chunk)); };
  if (nc <= 1 || num_threads() == 1 || tbb::this_task_arena::max_concurrency() == 1) {
    for (std::size_t c = 0; c < nc; ++c) run(c);
    return;
  }
  tbb::parallel_for(std::size_t{0}, nc, run);
}

}  // namespace gg
