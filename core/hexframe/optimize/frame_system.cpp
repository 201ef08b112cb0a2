#include "hexframe/optimize/frame_system.h"

#include <algorithm>
#include <array>
#include <limits>
#include <string>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/util/assert.h"
#include "hexframe/util/cores.h"
#include "hexframe/util/error.h"

namespace hexframe {
namespace frame {

using Eigen::Vector3d;

namespace {

// The preconditioner of the frame system's CG (linear_solve.h); measured in
// docs/FRAME_ENERGY.md "Solve".
constexpr Preconditioner kFramePreconditioner = Preconditioner::Diagonal;

// Per node (CSR) the hexes whose local nodes include it, in hex order.
void node_hexes_of(const FrameUnknowns& u, std::vector<int>& start, std::vector<int>& hexes) {
  start.assign(u.nnodes + 1, 0);
  for (int node : u.hex_node_list) ++start[node + 1];
  for (int k = 0; k < u.nnodes; ++k) start[k + 1] += start[k];
  hexes.resize(start[u.nnodes]);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int h = 0; h < u.nh; ++h)
    for (int i = u.hex_node_start[h]; i < u.hex_node_start[h + 1]; ++i)
      hexes[fill[u.hex_node_list[i]]++] = h;
}

}  // namespace

FrameSystem::FrameSystem(const StageInput& in, std::function<bool()> stop)
    : in_(in), stop_(std::move(stop)), pool_(std::make_unique<WorkerPool>(worker_threads(in.options.threads))) {
  if (!build_frame_unknowns(in, [this](int h) { return tick(h); }, u_)) return;
  build_pattern();
  if (stopped_) return;
  build_rebuild_matrix();
  if (stopped_) return;
  eq_.b.setZero(u_.ndofs);
  z0_.setZero(u_.ndofs);
}

double FrameSystem::energy_at(const Eigen::VectorXd& z) const {
  Eigen::VectorXd az;
  spd_multiply(eq_.A, true, z, az);
  return z.dot(az) - 2.0 * eq_.b.dot(z) + eq_.constant;
}

SolveInfo FrameSystem::solve(Eigen::VectorXd& z) {
  SolveOptions so = solve_options();
  so.preconditioner = kFramePreconditioner;
  so.blocks3 = u_.nnodes;
  const SolveInfo info = solve_spd(eq_.A, eq_.b, z, so);
  if (info.stopped) stopped_ = true;
  return info;
}

SolveOptions FrameSystem::solve_options() {
  SolveOptions so;
  so.tolerance = in_.options.frame_solver_tolerance;
  so.lower_only = true;
  so.pool = pool_.get();
  if (stop_) so.should_stop = [this] { return poll(); };
  return so;
}

bool FrameSystem::for_each_polled(int n, const std::function<void(int, int)>& f) {
  for (int b0 = 0; b0 < n; b0 += kPollEvery) {
    if (poll()) return false;
    const int b1 = std::min(n, b0 + kPollEvery);
    pool_->run(b1 - b0, kFootRange, [&](int w, int b, int e) {
      for (int i = b0 + b; i < b0 + e; ++i) f(w, i);
    });
  }
  return true;
}

// The fixed pattern of A, lower triangle: every pair of nodes that share a
// hex, 3x3 blocks, plus each a-dof with its vertex's block. Built as CSC
// directly: the hexes of each node (counted, then filled), then per node the
// nodes >= it among those hexes' nodes, counted in a first pass and written
// in a second.
void FrameSystem::build_pattern() {
  const int nh = u_.nh, nnodes = u_.nnodes, ndofs = u_.ndofs;
  std::vector<int> node_hex_start, node_hexes;
  node_hexes_of(u_, node_hex_start, node_hexes);
  auto adof_of = [&](int k) { return k >= nh ? u_.vert_adof[u_.node_vert[k - nh]] : -1; };
  // Per worker: a stamp per node and the gathered list.
  struct Scratch {
    std::vector<int> mark, nbrs;
  };
  std::vector<Scratch> scratch(pool_->size());
  for (Scratch& sc : scratch) sc.mark.assign(nnodes, -1);
  // The nodes l >= k sharing a hex with node k, sorted, into nbrs.
  auto gather = [&](int k, Scratch& sc) {
    sc.nbrs.clear();
    for (int i = node_hex_start[k]; i < node_hex_start[k + 1]; ++i) {
      const int h = node_hexes[i];
      for (int j = u_.hex_node_start[h]; j < u_.hex_node_start[h + 1]; ++j) {
        const int l = u_.hex_node_list[j];
        if (l >= k && sc.mark[l] != k) {
          sc.mark[l] = k;
          sc.nbrs.push_back(l);
        }
      }
    }
    std::sort(sc.nbrs.begin(), sc.nbrs.end());
  };
  // Pass 1: column sizes. Column 3k+c holds rows 3k+c..3k+2 of its own
  // block, the 3 rows of every other neighbour block, and its a-dof.
  std::vector<long long> col_size(ndofs + 1, 0);
  if (!for_each_polled(nnodes, [&](int w, int k) {
        gather(k, scratch[w]);
        const long long others = 3 * (static_cast<long long>(scratch[w].nbrs.size()) - 1);
        const int extra = adof_of(k) >= 0 ? 1 : 0;
        for (int c = 0; c < 3; ++c) col_size[3 * k + c + 1] = (3 - c) + others + extra;
      }))
    return;
  for (int d = 3 * nnodes; d < ndofs; ++d) col_size[d + 1] = 1;
  for (int d = 0; d < ndofs; ++d) col_size[d + 1] += col_size[d];
  const long long nnz = col_size[ndofs];
  if (nnz > std::numeric_limits<int>::max())
    throw Error("frame stage: the system has " + std::to_string(nnz) +
                " nonzeros, more than this build's 32-bit indices can hold");
  Eigen::SparseMatrix<double>& A = eq_.A;
  A = Eigen::SparseMatrix<double>(ndofs, ndofs);
  A.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* outer = A.outerIndexPtr();
  int* inner = A.innerIndexPtr();
  for (int d = 0; d <= ndofs; ++d) outer[d] = static_cast<int>(col_size[d]);
  std::vector<long long>().swap(col_size);
  for (Scratch& sc : scratch) std::fill(sc.mark.begin(), sc.mark.end(), -1);
  // Pass 2: rows (each node writes its own three columns), values zeroed
  // alongside so that their pages are first touched by both threads.
  double* val = A.valuePtr();
  if (!for_each_polled(nnodes, [&](int w, int k) {
        gather(k, scratch[w]);
        const int adof = adof_of(k);
        for (int c = 0; c < 3; ++c) {
          int pos = outer[3 * k + c];
          for (int l : scratch[w].nbrs)
            for (int r = (l == k ? c : 0); r < 3; ++r) inner[pos++] = 3 * l + r;
          if (adof >= 0) inner[pos++] = adof;
          HF_ASSERT(pos == outer[3 * k + c + 1]);
        }
        std::fill(val + outer[3 * k], val + outer[3 * k + 3], 0.0);
      }))
    return;
  for (int d = 3 * nnodes; d < ndofs; ++d) {
    inner[outer[d]] = d;
    val[outer[d]] = 0.0;
  }
  HF_ASSERT(A.isCompressed());
}

// The rebuild's Interior vertices and their edge adjacency (CSR).
void FrameSystem::build_rebuild_adjacency() {
  const HexMesh& mesh = in_.mesh;
  const int nv = mesh.nverts();
  vert_int_.assign(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (u_.role[v] == FrameRole::Interior) {
      vert_int_[v] = static_cast<int>(int_vert_.size());
      int_vert_.push_back(v);
    }
  const int ni = static_cast<int>(int_vert_.size());
  const std::vector<std::array<int, 2>> edges = mesh_edges(mesh);
  adj_start_.assign(ni + 1, 0);
  for (const auto& e : edges) {
    const int a = vert_int_[e[0]], b = vert_int_[e[1]];
    if (a >= 0 && b >= 0) {
      ++adj_start_[a + 1];
      ++adj_start_[b + 1];
    }
  }
  for (int j = 0; j < ni; ++j) adj_start_[j + 1] += adj_start_[j];
  adj_list_.resize(adj_start_[ni]);
  std::vector<int> fill(adj_start_.begin(), adj_start_.end() - 1);
  for (const auto& e : edges) {  // edges are sorted: each row's list comes out in the old order
    const int a = vert_int_[e[0]], b = vert_int_[e[1]];
    if (a >= 0 && b >= 0) {
      adj_list_[fill[a]++] = b;
      adj_list_[fill[b]++] = a;
    }
  }
}

// The fixed matrix R = sum_h (1/64) P_h^T P_h + lambda I (lower triangle,
// CSC built directly: entry (a, b) is lambda [a = b] + (hexes containing
// both) / 64).
void FrameSystem::build_rebuild_matrix() {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  build_rebuild_adjacency();
  const int ni = static_cast<int>(int_vert_.size());
  if (poll()) return;
  lambda_ = in_.options.frame_rebuild_weight;
  // Per worker: a hex count per row and the gathered rows.
  struct Scratch {
    std::vector<int> count, rows;
  };
  std::vector<Scratch> scratch(pool_->size());
  for (Scratch& sc : scratch) sc.count.assign(ni, 0);
  auto gather = [&](int j, Scratch& sc) {  // rows >= j sharing a hex with row j, sorted; count[] = hexes
    sc.rows.clear();
    const int v = int_vert_[j];
    for (int k = topo.vert_hex_start[v]; k < topo.vert_hex_start[v + 1]; ++k)
      for (int w : mesh.hexes[topo.vert_hexes[k]]) {
        const int i = vert_int_[w];
        if (i < j) continue;
        if (sc.count[i]++ == 0) sc.rows.push_back(i);
      }
    std::sort(sc.rows.begin(), sc.rows.end());
  };
  std::vector<int> outer(ni + 1, 0);
  if (!for_each_polled(ni, [&](int w, int j) {
        gather(j, scratch[w]);
        outer[j + 1] = static_cast<int>(scratch[w].rows.size());
        for (int i : scratch[w].rows) scratch[w].count[i] = 0;
      }))
    return;
  for (int j = 0; j < ni; ++j) outer[j + 1] += outer[j];
  R_ = Eigen::SparseMatrix<double>(ni, ni);
  R_.resizeNonZeros(outer[ni]);
  std::copy(outer.begin(), outer.end(), R_.outerIndexPtr());
  int* inner = R_.innerIndexPtr();
  double* val = R_.valuePtr();
  for_each_polled(ni, [&](int w, int j) {
    Scratch& sc = scratch[w];
    gather(j, sc);
    int pos = outer[j];
    for (int i : sc.rows) {
      inner[pos] = i;
      // Each hex containing both vertices adds 1/64 once per ordered pair
      // of their corners; k/64 is exact, as was the sum of k triplets.
      val[pos] = sc.count[i] / 64.0 + (i == j ? lambda_ : 0.0);
      sc.count[i] = 0;
      ++pos;
    }
  });
}

void FrameSystem::scatter(int h, const LocalSystem& ls, int part, int parts) {
  const int* nodes = u_.hex_node_list.data() + u_.hex_node_start[h];
  const int* outer = eq_.A.outerIndexPtr();
  double* val = eq_.A.valuePtr();
  for (int k = 0; k < ls.m; ++k) {
    const int gk = nodes[k];
    if ((gk / kScatterBlock) % parts != part) continue;
    eq_.b.segment<3>(3 * gk) += ls.r.segment<3>(3 * k);
    for (int l = 0; l < ls.m; ++l) {
      const int gl = nodes[l];
      if (gl < gk) continue;  // upper triangle: not stored
      // Column 3gk+c holds rows 3gk+c..3gk+2, then the three rows of each
      // neighbour block in order (build_pattern): block gl's rows start c
      // places earlier in it than in column 3gk, so one search serves all
      // three columns.
      const int rel = gl == gk ? 0
                               : static_cast<int>(FrameEquations::entry(eq_.A, 3 * gl, 3 * gk) - val -
                                                  outer[3 * gk]);
      for (int c = 0; c < 3; ++c) {
        const int r0 = gl == gk ? c : 0;
        double* v = val + outer[3 * gk + c] + (gl == gk ? 0 : rel - c);
        for (int r = r0; r < 3; ++r) *v++ += ls.K(3 * l + r, 3 * k + c);
      }
    }
  }
}

bool FrameSystem::assemble_hexes(const std::vector<Vector3d>& p) {
  // The hexes' local systems in chunks: computed side by side, then
  // scattered by column ranges, every entry in hex order (the bits of a
  // serial assembly on any number of threads).
  const int nh = u_.nh;
  const int nchunk = pool_->size() > 1 ? kAssembleChunk : 1;
  if (static_cast<int>(local_.size()) < nchunk) local_.resize(nchunk);
  auto local = [&](int h, LocalSystem& ls) {
    frame_hex_terms(in_, u_, targets_, h, p, ls);
    z0_.segment<3>(3 * h) = frame_hex_center(in_.mesh, p, h);
  };
  for (int h0 = 0; h0 < nh; h0 += nchunk) {
    if (tick(h0)) return false;
    const int h1 = std::min(nh, h0 + nchunk);
    if (h1 - h0 == 1) {
      local(h0, local_[0]);
      scatter(h0, local_[0], 0, 1);
      eq_.constant += local_[0].constant;
      continue;
    }
    pool_->run(h1 - h0, kLocalRange, [&](int, int b, int e) {
      for (int i = b; i < e; ++i) local(h0 + i, local_[i]);
    });
    const int parts = pool_->size();
    pool_->run(parts, 1, [&](int, int b, int e) {
      for (int part = b; part < e; ++part)
        for (int h = h0; h < h1; ++h) scatter(h, local_[h - h0], part, parts);
    });
    for (int h = h0; h < h1; ++h) eq_.constant += local_[h - h0].constant;
  }
  return true;
}

void FrameSystem::assemble_vertices(const std::vector<Vector3d>& p) {
  // The boundary vertices' closest reference points side by side (the
  // reference surface is thread-safe), then their terms in vertex order.
  foot_.resize(u_.node_vert.size());
  pool_->run(static_cast<int>(u_.node_vert.size()), kFootRange, [&](int, int b, int e) {
    for (int j = b; j < e; ++j) {
      const int v = u_.node_vert[j];
      if (u_.slides(v)) foot_[j] = frame_foot(in_, u_, v, p[v]);
    }
  });
  for (int v = 0; v < in_.mesh.nverts(); ++v) {
    const int k = u_.vert_node[v];
    if (k < 0) continue;
    z0_.segment<3>(3 * k) = p[v];
    if (u_.vert_adof[v] >= 0) z0_[u_.vert_adof[v]] = 0.0;
    frame_vertex_terms(in_, u_, targets_, v, foot_[k - u_.nh], p, eq_);
  }
}

bool FrameSystem::assemble(const std::vector<Vector3d>& p) {
  if (!frame_targets(in_, u_, p, targets_)) return false;
  double* val = eq_.A.valuePtr();
  pool_->run(static_cast<int>(eq_.A.nonZeros()), kZeroRange,
             [&](int, int b, int e) { std::fill(val + b, val + e, 0.0); });
  eq_.b.setZero();
  eq_.constant = 0;
  if (!assemble_hexes(p)) return false;
  assemble_vertices(p);
  frame_membrane_terms(in_, u_, targets_, p, eq_);
  return true;
}

Eigen::MatrixXd FrameSystem::rebuild_rhs(const Eigen::VectorXd& z, const std::vector<Vector3d>& cur,
                                         const std::vector<Vector3d>& p) const {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  const int nh = u_.nh;
  const int ni = static_cast<int>(int_vert_.size());
  // The paper's rule, x_v = mean of its hexes' centers, plus the offset
  // the current mesh has from that rule, smoothed over edge neighbours.
  std::vector<Vector3d> cur_center(nh);
  for (int h = 0; h < nh; ++h) cur_center[h] = frame_hex_center(mesh, cur, h);
  std::vector<Vector3d> offset(ni), mean_new(ni);
  for (int j = 0; j < ni; ++j) {
    const int v = int_vert_[j];
    Vector3d mc = Vector3d::Zero(), mn = Vector3d::Zero();
    const int k0 = topo.vert_hex_start[v], k1 = topo.vert_hex_start[v + 1];
    for (int k = k0; k < k1; ++k) {
      mc += cur_center[topo.vert_hexes[k]];
      mn += z.segment<3>(3 * topo.vert_hexes[k]);
    }
    offset[j] = cur[v] - mc / (k1 - k0);
    mean_new[j] = mn / (k1 - k0);
  }
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(ni, 3);
  for (int j = 0; j < ni; ++j) {
    Vector3d o = offset[j];
    for (int a = adj_start_[j]; a < adj_start_[j + 1]; ++a) o += offset[adj_list_[a]];
    o /= static_cast<double>(1 + adj_start_[j + 1] - adj_start_[j]);
    rhs.row(j) = lambda_ * (mean_new[j] + o).transpose();
  }
  // The fit: the new mesh's hex centers should be the solved centers.
  for (int h = 0; h < nh; ++h) {
    Vector3d t = z.segment<3>(3 * h);
    for (int v : mesh.hexes[h])
      if (vert_int_[v] < 0) t -= p[v] / 8.0;
    for (int v : mesh.hexes[h])
      if (vert_int_[v] >= 0) rhs.row(vert_int_[v]) += (t / 8.0).transpose();
  }
  return rhs;
}

void FrameSystem::rebuild(const Eigen::VectorXd& z, std::vector<Vector3d>& p) {
  const std::vector<Vector3d> cur = p;
  // Boundary unknowns: solved, then projected back onto the reference
  // (vertices side by side: each writes its own p[v]).
  pool_->run(in_.mesh.nverts(), kFootRange, [&](int, int vb, int ve) {
    for (int v = vb; v < ve; ++v) {
      if (u_.slides(v))
        p[v] = frame_foot(in_, u_, v, z.segment<3>(3 * u_.vert_node[v])).point;
      else if (u_.role[v] == FrameRole::Corner)
        p[v] = in_.input_points[v];
    }
  });
  const int ni = static_cast<int>(int_vert_.size());
  if (ni == 0) return;
  const Eigen::MatrixXd rhs = rebuild_rhs(z, cur, p);
  const SolveOptions so = solve_options();
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd x(ni);
    for (int j = 0; j < ni; ++j) x[j] = cur[int_vert_[j]][c];
    const Eigen::VectorXd b = rhs.col(c);
    if (solve_spd(R_, b, x, so).stopped) return;
    for (int j = 0; j < ni; ++j) p[int_vert_[j]][c] = x[j];
  }
}

int FrameSystem::limit_steps(const std::vector<Vector3d>& cur, std::vector<Vector3d>& next,
                             int* ratio_cuts) const {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  const int nv = mesh.nverts(), nh = u_.nh;
  const double ratio_floor = in_.options.min_edge_ratio;
  std::vector<double> sj_cur(nh), sj_next(nh), ratio_bound(nh);
  auto corners = [&](const std::vector<Vector3d>& p, int h) {
    std::array<Vector3d, 8> c;
    for (int lv = 0; lv < 8; ++lv) c[lv] = p[mesh.hexes[h][lv]];
    return c;
  };
  // A hex is cut back when it was valid and inverts, or when its edge ratio
  // falls below min(its current ratio, Options::min_edge_ratio).
  auto violates = [&](int h) {
    const auto c = corners(next, h);
    sj_next[h] = hex_scaled_jacobian(c);
    if (sj_cur[h] > 0 && sj_next[h] <= 0) return 1;
    return hex_edge_ratio(c) < ratio_bound[h] ? 2 : 0;
  };
  std::vector<int> kind(nh, 0);
  pool_->run(nh, kHexRange, [&](int, int b, int e) {
    for (int h = b; h < e; ++h) {
      const auto c = corners(cur, h);
      sj_cur[h] = hex_scaled_jacobian(c);
      ratio_bound[h] = std::min(hex_edge_ratio(c), ratio_floor);
      kind[h] = violates(h);
    }
  });
  std::vector<int> bad;
  int nratio = 0;
  for (int h = 0; h < nh; ++h)
    if (kind[h]) {
      bad.push_back(h);
      if (kind[h] == 2) ++nratio;
    }
  if (ratio_cuts) *ratio_cuts = nratio;
  const std::vector<Vector3d> target = next;
  std::vector<double> step(nv, 1.0);
  std::vector<int> stamp(nh, -1), vstamp(nv, -1);
  int cut = 0;
  for (int round = 0; !bad.empty(); ++round) {
    std::vector<int> touched;
    for (int h : bad)
      for (int v : mesh.hexes[h]) {
        if (vstamp[v] == round || step[v] == 0.0 || next[v] == cur[v]) continue;
        vstamp[v] = round;
        if (step[v] == 1.0) ++cut;
        step[v] = round >= 4 ? 0.0 : 0.5 * step[v];
        Vector3d x = cur[v] + step[v] * (target[v] - cur[v]);
        if (u_.slides(v)) x = frame_foot(in_, u_, v, x).point;
        if (step[v] == 0.0) x = cur[v];
        next[v] = x;
        touched.push_back(v);
      }
    bad.clear();
    for (int v : touched)
      for (int k = topo.vert_hex_start[v]; k < topo.vert_hex_start[v + 1]; ++k) {
        const int h = topo.vert_hexes[k];
        if (stamp[h] == round) continue;
        stamp[h] = round;
        if (violates(h)) bad.push_back(h);
      }
    if (touched.empty()) break;
  }
  return cut;
}

}  // namespace frame
}  // namespace hexframe
