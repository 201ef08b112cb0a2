// colour_by_hexes: groups vertices so that no two of a group share a hex.
//
// Input : verts, the vertices to colour, in the order that decides (each
//         takes the lowest colour that none of its hexes holds yet); topo,
//         the mesh's vertex-to-hex incidence; hex_masks, scratch of one word
//         per hex, all zero on entry and again on return.
// Output: classes.verts holds the vertices grouped by colour, each group in
//         input order; group c is [classes.start[c], classes.start[c + 1]).
//         Colours 0..63 are independent sets; colour kCrowdedColour (64)
//         collects the vertices whose hexes already held all 64, which
//         share hexes and must be visited one after the other.
// Why   : polish and the untangler relax the vertices of one colour in
//         parallel (a vertex writes only itself, reads only its hexes'
//         corners), and the colouring depends on the vertex order alone,
//         so their results do not depend on the thread count.
// Cost  : O(sum of the vertices' hex counts).
//
// run_colour: body(worker, begin, end) over the positions [start[c],
// start[c + 1]) of classes.verts (body indexes classes.verts itself): on the
// pool in ranges of kColourChunk from kMinParallelColour vertices on (below,
// waking the threads costs more than it saves; a vertex visit is some
// microseconds), else in one call on the caller's thread, as always for
// kCrowdedColour, whose vertices share hexes.
//
// colour_running_first: colour_by_hexes, and body run over colour 0 as
// run_colour(classes, 0, ...) would, returning when both are done; the
// other colours are left to run_colour. On a pool of two or more threads,
// and from kMinOverlap vertices on, colour 0 runs while the colouring goes
// on: a vertex's colour is final once assigned, so its visit may start at
// once, and the colouring (serial, a random walk through per-hex masks)
// no longer leaves the other core idle.
// The bodies must not touch the topology's masks (they never do: they
// move vertices). Same classes, same visits as colouring then run_colour.
#pragma once

#include <cstdint>
#include <vector>

#include "hexframe/analysis/topology.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

constexpr int kCrowdedColour = 64;
constexpr int kMinParallelColour = 64;
constexpr int kColourChunk = 8;
constexpr int kMinOverlap = 4096;

struct ColourClasses {
  std::vector<int> verts;
  std::vector<int> start;  // size colours + 1
  int count() const { return static_cast<int>(start.size()) - 1; }
};

void colour_by_hexes(const std::vector<int>& verts, const HexTopology& topo,
                     std::vector<std::uint64_t>& hex_masks, ColourClasses& classes);

void run_colour(const ColourClasses& classes, int c, WorkerPool& pool, const WorkerPool::Body& body);

void colour_running_first(const std::vector<int>& verts, const HexTopology& topo,
                          std::vector<std::uint64_t>& hex_masks, ColourClasses& classes, WorkerPool& pool,
                          const WorkerPool::Body& body);

}  // namespace hexframe
