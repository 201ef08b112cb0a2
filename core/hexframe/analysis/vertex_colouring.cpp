#include "hexframe/analysis/vertex_colouring.h"

#include <algorithm>
#include <atomic>
#include <thread>

namespace hexframe {

namespace {

// The greedy colouring. Colour 0's vertices go to classes.verts[0, ...) as
// they are found, which is where the stable counting sort puts them, and
// found(n) is called with their count after each; the other colours are
// placed at the end. classes.verts has its final size before the first
// found(), and no element below start[1] is written after it.
template <class Found>
void colour_greedy(const std::vector<int>& verts, const HexTopology& topo, std::vector<std::uint64_t>& hex_masks,
                   ColourClasses& classes, Found found) {
  std::vector<int> colour(verts.size());
  classes.verts.resize(verts.size());
  int ncolours = 0, nfirst = 0;
  for (size_t i = 0; i < verts.size(); ++i) {
    const int v = verts[i];
    std::uint64_t used = 0;
    for (int j = topo.vert_hex_start[v]; j < topo.vert_hex_start[v + 1]; ++j) used |= hex_masks[topo.vert_hexes[j]];
    int c = kCrowdedColour;
    if (~used) {
      c = 0;
      while (used >> c & 1u) ++c;
      for (int j = topo.vert_hex_start[v]; j < topo.vert_hex_start[v + 1]; ++j)
        hex_masks[topo.vert_hexes[j]] |= std::uint64_t{1} << c;
    }
    colour[i] = c;
    ncolours = std::max(ncolours, c + 1);
    if (c == 0) {
      classes.verts[nfirst++] = v;
      found(nfirst);
    }
  }
  for (int v : verts)
    for (int j = topo.vert_hex_start[v]; j < topo.vert_hex_start[v + 1]; ++j) hex_masks[topo.vert_hexes[j]] = 0;
  // A stable counting sort by colour; colour 0 is in place already.
  classes.start.assign(ncolours + 1, 0);
  for (int c : colour) ++classes.start[c + 1];
  for (int c = 0; c < ncolours; ++c) classes.start[c + 1] += classes.start[c];
  std::vector<int> fill(classes.start.begin(), classes.start.end() - 1);
  for (size_t i = 0; i < verts.size(); ++i)
    if (colour[i] != 0) classes.verts[fill[colour[i]]++] = verts[i];
}

}  // namespace

void colour_by_hexes(const std::vector<int>& verts, const HexTopology& topo,
                     std::vector<std::uint64_t>& hex_masks, ColourClasses& classes) {
  colour_greedy(verts, topo, hex_masks, classes, [](int) {});
}

void run_colour(const ColourClasses& classes, int c, WorkerPool& pool, const WorkerPool::Body& body) {
  const int b = classes.start[c], n = classes.start[c + 1] - b;
  if (c == kCrowdedColour || n < kMinParallelColour) {
    if (n > 0) body(0, b, b + n);
    return;
  }
  pool.run(n, kColourChunk, [&](int w, int lo, int hi) { body(w, b + lo, b + hi); });
}

void colour_running_first(const std::vector<int>& verts, const HexTopology& topo,
                          std::vector<std::uint64_t>& hex_masks, ColourClasses& classes, WorkerPool& pool,
                          const WorkerPool::Body& body) {
  if (pool.size() < 2 || static_cast<int>(verts.size()) < kMinOverlap) {
    colour_by_hexes(verts, topo, hex_masks, classes);
    if (classes.count() > 0) run_colour(classes, 0, pool, body);
    return;
  }
  // Positions [0, published) of colour 0 are final; [0, taken) are handed
  // out. Whoever runs range 0 colours first, then joins the visits.
  std::atomic<int> published{0}, taken{0};
  std::atomic<bool> done{false};
  auto visit = [&](int worker) {
    for (;;) {
      const bool last = done.load(std::memory_order_acquire);
      const int end = published.load(std::memory_order_acquire);
      int begin = taken.load(std::memory_order_relaxed);
      if (begin >= end) {
        if (last) return;
        std::this_thread::yield();
        continue;
      }
      if (!last && end - begin < kColourChunk) {  // wait for a whole range
        std::this_thread::yield();
        continue;
      }
      const int hi = std::min(end, begin + kColourChunk);
      if (taken.compare_exchange_weak(begin, hi, std::memory_order_relaxed)) body(worker, begin, hi);
    }
  };
  pool.run(pool.size(), 1, [&](int worker, int lo, int hi) {
    for (int r = lo; r < hi; ++r) {
      if (r == 0) {
        try {
          colour_greedy(verts, topo, hex_masks, classes,
                        [&](int n) { published.store(n, std::memory_order_release); });
        } catch (...) {
          done.store(true, std::memory_order_release);
          throw;
        }
        done.store(true, std::memory_order_release);
      }
      visit(worker);
    }
  });
}

}  // namespace hexframe
