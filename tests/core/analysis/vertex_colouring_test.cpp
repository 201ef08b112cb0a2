// colour_by_hexes: on grids, no two vertices of one colour (below the crowded
// colour) share a hex, every input vertex appears exactly once, each group
// keeps the input order, the result depends on the order given (and only on
// it), and the scratch masks come back zeroed. A vertex whose hexes hold all
// 64 colours goes to kCrowdedColour. run_colour covers each position of a
// colour once, and runs small and crowded colours in one call on worker 0.
// colour_running_first gives the same classes and visits each position of
// colour 0 once, also while the colouring is still going on.
#include "hexframe/analysis/vertex_colouring.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <numeric>
#include <random>
#include <set>

#include "hexframe/analysis/topology.h"
#include "support/mesh_builders.h"

namespace {

using namespace hexframe;

void expect_valid(const std::vector<int>& verts, const HexTopology& topo, const ColourClasses& cc) {
  ASSERT_EQ(cc.verts.size(), verts.size());
  ASSERT_GE(cc.count(), verts.empty() ? 0 : 1);
  std::vector<int> sorted_in = verts, sorted_out = cc.verts;
  std::sort(sorted_in.begin(), sorted_in.end());
  std::sort(sorted_out.begin(), sorted_out.end());
  EXPECT_EQ(sorted_in, sorted_out);
  std::vector<int> position(topo.vert_hex_start.size(), -1);
  for (size_t i = 0; i < verts.size(); ++i) position[verts[i]] = static_cast<int>(i);
  for (int c = 0; c < cc.count(); ++c) {
    std::set<int> hexes;
    for (int i = cc.start[c]; i < cc.start[c + 1]; ++i) {
      const int v = cc.verts[i];
      if (i > cc.start[c]) {
        EXPECT_LT(position[cc.verts[i - 1]], position[v]) << "colour " << c;
      }
      if (c == kCrowdedColour) continue;
      for (int j = topo.vert_hex_start[v]; j < topo.vert_hex_start[v + 1]; ++j)
        EXPECT_TRUE(hexes.insert(topo.vert_hexes[j]).second) << "colour " << c << " shares a hex";
    }
  }
}

// All vertices of `mesh`, in a shuffled order.
std::vector<int> shuffled_vertices(const HexMesh& mesh, unsigned seed) {
  std::vector<int> verts(mesh.nverts());
  std::iota(verts.begin(), verts.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(verts.begin(), verts.end(), rng);
  return verts;
}

TEST(VertexColouring, ColoursAreIndependentSetsInInputOrder) {
  const HexMesh mesh = test::make_grid(6, 5, 4);
  const HexTopology topo = build_topology(mesh, "grid");
  std::vector<std::uint64_t> masks(mesh.nhexes(), 0);
  std::vector<int> verts = shuffled_vertices(mesh, 3);
  ColourClasses cc;
  colour_by_hexes(verts, topo, masks, cc);
  expect_valid(verts, topo, cc);
  EXPECT_LE(cc.count(), 27);  // a vertex's star touches at most 26 others
  EXPECT_TRUE(std::all_of(masks.begin(), masks.end(), [](std::uint64_t m) { return m == 0; }));
  ColourClasses again;
  colour_by_hexes(verts, topo, masks, again);
  EXPECT_EQ(again.verts, cc.verts);
  EXPECT_EQ(again.start, cc.start);
  // Index order on a structured grid needs exactly 8 colours.
  std::sort(verts.begin(), verts.end());
  colour_by_hexes(verts, topo, masks, cc);
  expect_valid(verts, topo, cc);
  EXPECT_EQ(cc.count(), 8);
}

TEST(VertexColouring, ASubsetAndAnEmptyList) {
  const HexMesh mesh = test::make_grid(4, 4, 4);
  const HexTopology topo = build_topology(mesh, "grid");
  std::vector<std::uint64_t> masks(mesh.nhexes(), 0);
  std::vector<int> verts;
  for (int v = 0; v < mesh.nverts(); v += 3) verts.push_back(v);
  ColourClasses cc;
  colour_by_hexes(verts, topo, masks, cc);
  expect_valid(verts, topo, cc);
  colour_by_hexes({}, topo, masks, cc);
  EXPECT_TRUE(cc.verts.empty());
  EXPECT_EQ(cc.count(), 0);
}

TEST(VertexColouring, AVertexWithEveryColourTakenIsCrowded) {
  const HexMesh mesh = test::make_grid(2, 2, 2);
  const HexTopology topo = build_topology(mesh, "grid");
  // Every hex already holds colours 0..63, as if 64 earlier vertices had
  // taken them (masks set by hand, outside the zero-on-entry contract, since
  // a hex mesh rarely crowds 64 vertices around one): none is left.
  std::vector<std::uint64_t> masks(mesh.nhexes(), ~std::uint64_t{0});
  ColourClasses cc;
  colour_by_hexes({13}, topo, masks, cc);  // the centre vertex of the 2x2x2 grid
  ASSERT_EQ(cc.count(), kCrowdedColour + 1);
  EXPECT_EQ(cc.start[kCrowdedColour], 0);
  EXPECT_EQ(cc.verts, std::vector<int>{13});
}

TEST(VertexColouring, RunColourCoversEachPositionOnce) {
  const HexMesh mesh = test::make_grid(12, 12, 12);
  const HexTopology topo = build_topology(mesh, "grid");
  std::vector<std::uint64_t> masks(mesh.nhexes(), 0);
  std::vector<int> verts(mesh.nverts());
  std::iota(verts.begin(), verts.end(), 0);
  ColourClasses cc;
  colour_by_hexes(verts, topo, masks, cc);
  ASSERT_GE(cc.start[1] - cc.start[0], kMinParallelColour);  // colour 0 goes to the pool
  WorkerPool pool(3);
  std::vector<std::atomic<int>> hits(cc.verts.size());
  for (int c = 0; c < cc.count(); ++c)
    run_colour(cc, c, pool, [&](int, int b, int e) {
      for (int i = b; i < e; ++i) {
        EXPECT_GE(i, cc.start[c]);
        EXPECT_LT(i, cc.start[c + 1]);
        ++hits[i];
      }
    });
  for (auto& h : hits) EXPECT_EQ(h.load(), 1);
  // A crowded colour: one call, on the caller (worker 0).
  ColourClasses crowded;
  crowded.start.assign(kCrowdedColour + 2, 0);
  crowded.start[kCrowdedColour + 1] = 500;
  crowded.verts.assign(500, 0);
  int calls = 0, worker = -1;
  run_colour(crowded, kCrowdedColour, pool, [&](int w, int b, int e) {
    ++calls;
    worker = w;
    EXPECT_EQ(b, 0);
    EXPECT_EQ(e, 500);
  });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(worker, 0);
}

TEST(VertexColouring, ColourRunningFirstMatchesColourThenRun) {
  const HexMesh mesh = test::make_grid(20, 20, 20);  // 9261 vertices: above kMinOverlap
  const HexTopology topo = build_topology(mesh, "grid");
  std::vector<std::uint64_t> masks(mesh.nhexes(), 0);
  const std::vector<int> verts = shuffled_vertices(mesh, 7);
  ASSERT_GE(static_cast<int>(verts.size()), kMinOverlap);
  ColourClasses expected;
  colour_by_hexes(verts, topo, masks, expected);
  for (int threads : {1, 2, 3}) {
    WorkerPool pool(threads);
    ColourClasses cc;
    std::vector<std::atomic<int>> hits(verts.size());
    colour_running_first(verts, topo, masks, cc, pool, [&](int w, int b, int e) {
      EXPECT_GE(w, 0);
      EXPECT_LT(w, pool.size());
      for (int i = b; i < e; ++i) {
        ++hits[i];
        // The vertex at a position handed out is already its final one.
        EXPECT_EQ(cc.verts[i], expected.verts[i]) << "position " << i;
      }
      // Slow visits, so that the colouring is still running for most of
      // them when there are two threads.
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    });
    EXPECT_EQ(cc.verts, expected.verts) << threads << " threads";
    EXPECT_EQ(cc.start, expected.start) << threads << " threads";
    for (size_t i = 0; i < hits.size(); ++i)
      EXPECT_EQ(hits[i].load(), static_cast<int>(i) < expected.start[1] ? 1 : 0) << "position " << i;
    EXPECT_TRUE(std::all_of(masks.begin(), masks.end(), [](std::uint64_t m) { return m == 0; }));
  }
}

}  // namespace
