#include "mpm/grid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "mpm/errors.h"

namespace mpm {

SparseGrid::SparseGrid(const double origin[3], double h, int ghost_nodes) : h_(h), ghost_(ghost_nodes) {
  for (int d = 0; d < 3; ++d) origin_[d] = origin[d];
}

void SparseGrid::set_subdomain(const Decomposition &dec) {
  // Pooled blocks are reused by the next activate(), which assumes them zeroed: zero them now, while
  // the old table still says which are in use.
  clear();
  for (int d = 0; d < 3; ++d) {
    // Owned: nodes with origin + i h in [sublo, subhi). A small tolerance keeps a node that lies on a
    // shared face (up to round-off) with exactly one of the two ranks, as both compute the same value.
    own_lo_[d] = static_cast<int>(std::ceil((dec.sublo[d] - origin_[d]) / h_ - 1e-9));
    own_hi_[d] = static_cast<int>(std::ceil((dec.subhi[d] - origin_[d]) / h_ - 1e-9));
    if (own_hi_[d] - own_lo_[d] < ghost_ && !(dec.at_lo[d] && dec.at_hi[d]))
      throw DomainError("MPM grid: a subdomain is " + std::to_string(own_hi_[d] - own_lo_[d]) +
                        " nodes wide along axis " + std::to_string(d) + ", fewer than the ghost layer (" +
                        std::to_string(ghost_) + "): use fewer ranks along it or a finer grid");
    box_lo_[d] = own_lo_[d] - ghost_;
    box_hi_[d] = own_hi_[d] + ghost_;
    // Nodes beyond a non-periodic outer face have no other owner: the outer rank owns them, so that
    // no particle's mass or momentum is dropped at the box boundary.
    if (dec.at_lo[d] && !dec.periodic[d]) own_lo_[d] = box_lo_[d];
    if (dec.at_hi[d] && !dec.periodic[d]) own_hi_[d] = box_hi_[d];
    nblk_[d] = (box_hi_[d] - box_lo_[d] + kBlock - 1) / kBlock;
  }
  table_.assign(static_cast<std::size_t>(nblk_[0]) * nblk_[1] * nblk_[2], -1);
}

int32_t SparseGrid::activate(std::size_t b) {
  const int32_t id = static_cast<int32_t>(active_.size());
  if (blocks_.size() <= active_.size()) {
    ++layout_version_;
    blocks_.emplace_back();
    std::memset(static_cast<void *>(blocks_.back().data()), 0, sizeof(blocks_.back()));
  }
  table_[b] = id;
  active_.push_back(b);
  active_ids_.push_back(id);
  const int bz = static_cast<int>(b % nblk_[2]);
  const int by = static_cast<int>((b / nblk_[2]) % nblk_[1]);
  const int bx = static_cast<int>(b / (static_cast<std::size_t>(nblk_[2]) * nblk_[1]));
  active_origin_.push_back({box_lo_[0] + bx * kBlock, box_lo_[1] + by * kBlock, box_lo_[2] + bz * kBlock});
  return id;
}

void SparseGrid::clear() {
  for (std::size_t a = 0; a < active_.size(); ++a) {
    table_[active_[a]] = -1;
    std::memset(static_cast<void *>(blocks_[active_ids_[a]].data()), 0, sizeof(blocks_[0]));
  }
  active_.clear();
  active_ids_.clear();
  active_origin_.clear();
  ++layout_version_;
}

std::size_t SparseGrid::allocated_bytes() const {
  return blocks_.size() * sizeof(blocks_[0]) + table_.size() * sizeof(int32_t);
}

// ------------------------------------------------------------------------------------------------ exchange
namespace {

constexpr int kTagData = 7302;  // + side: the two sides of an axis may go to the same rank

// One axis's swap: the buffers of both sides are sent at once and each received with its length probed,
// so that neither rank waits while the other packs or unpacks, and a message needs no count ahead of it.
void swap_buffers(MPI_Comm comm, const int to[2], const int from[2], const std::vector<double> (&send)[2],
                  std::vector<double> (&recv)[2]) {
  MPI_Request requests[2];
  int nrequests = 0;
  for (int side = 0; side < 2; ++side)
    if (to[side] != MPI_PROC_NULL)
      MPI_Isend(send[side].data(), static_cast<int>(send[side].size()), MPI_DOUBLE, to[side], kTagData + side, comm,
                &requests[nrequests++]);
  for (int side = 0; side < 2; ++side) {
    recv[side].clear();
    if (from[side] == MPI_PROC_NULL) continue;
    MPI_Status status;
    MPI_Probe(from[side], kTagData + side, comm, &status);
    int n = 0;
    MPI_Get_count(&status, MPI_DOUBLE, &n);
    recv[side].resize(static_cast<std::size_t>(n));
    MPI_Recv(recv[side].data(), n, MPI_DOUBLE, from[side], kTagData + side, comm, MPI_STATUS_IGNORE);
  }
  MPI_Waitall(nrequests, requests, MPI_STATUSES_IGNORE);
}

// Number of grid nodes across the periodic box along d (periodic axes need boxlen = n h).
int periodic_nodes(const Decomposition &dec, const SparseGrid &g, int d) {
  const double n = (dec.boxhi[d] - dec.boxlo[d]) / g.h();
  const int ni = static_cast<int>(std::lround(n));
  if (std::abs(n - ni) > 1e-6)
    throw DomainError("MPM grid: periodic axis " + std::to_string(d) + " has length " +
                      std::to_string(dec.boxhi[d] - dec.boxlo[d]) + ", not a multiple of the grid spacing " +
                      std::to_string(g.h()));
  return ni;
}

// Index shift for data sent towards `side` along d: non-zero when it crosses the periodic wrap.
int wrap_shift(const Decomposition &dec, const SparseGrid &g, int d, int side) {
  if (!dec.periodic[d]) return 0;
  const bool crosses = side == 0 ? dec.at_lo[d] : dec.at_hi[d];
  return crosses ? (side == 0 ? 1 : -1) * periodic_nodes(dec, g, d) : 0;
}

// Appends, for each node of [lo, hi) that `keep(node, out)` writes a record for, its index shifted by
// `shift` along d (the neighbour's numbering across a periodic face) followed by that record.
template <class Keep>
void pack_slab(SparseGrid &g, const std::array<int, 3> &lo, const std::array<int, 3> &hi, int d, int shift,
               std::vector<double> &out, Keep &&keep) {
  g.for_each_node_in(lo, hi, [&](int i, int j, int k, GridNode &n) {
    const std::size_t at = out.size();
    int s[3] = {i, j, k};
    s[d] += shift;
    out.insert(out.end(), {double(s[0]), double(s[1]), double(s[2])});
    if (!keep(n, out)) out.resize(at);
  });
}

// Calls use(i, j, k, record) for every record received from either side.
template <class Use>
void for_each_record(const std::vector<double> (&recv)[2], int record, Use &&use) {
  for (const std::vector<double> &in : recv)
    for (std::size_t r = 0; r < in.size(); r += 3 + record)
      use(static_cast<int>(in[r]), static_cast<int>(in[r + 1]), static_cast<int>(in[r + 2]), &in[r + 3]);
}

}  // namespace

// Sweep d sends the ghost slabs beyond the owned range along d. Ranges along axes already swept are
// the owned ones (their ghosts were forwarded in an earlier sweep); along later axes the whole box,
// so that corner contributions travel in two or three hops. `take(node, out)` appends a node's record
// (or returns false to skip it) and clears what it sent; `add(node, in)` sums a received record.
// Within an axis the two sides touch disjoint nodes (ghosts beyond either face are sent, owned nodes
// receive), so both are packed before and unpacked after one swap.
template <class Take, class Add>
void GridExchange::reverse_sweeps(SparseGrid &g, int record, Take &&take, Add &&add) {
  for (int d = 0; d < 3; ++d) {
    // A rank alone along a non-periodic axis owns its whole box along it: no slab, nothing to send.
    if (dec_.neighbor[d][0] == MPI_PROC_NULL && dec_.neighbor[d][1] == MPI_PROC_NULL) continue;
    const int to[2] = {dec_.neighbor[d][0], dec_.neighbor[d][1]}, from[2] = {dec_.neighbor[d][1], dec_.neighbor[d][0]};
    for (int side = 0; side < 2; ++side) {
      std::vector<double> &out = send_[side];
      out.clear();
      const int shift = wrap_shift(dec_, g, d, side);
      // The slab: beyond the owned range along d, owned along the axes already swept, the box elsewhere.
      std::array<int, 3> lo = g.box_lo(), hi = g.box_hi();
      for (int e = 0; e < d; ++e) {
        lo[e] = g.owned_lo()[e];
        hi[e] = g.owned_hi()[e];
      }
      if (side == 0)
        hi[d] = g.owned_lo()[d];
      else
        lo[d] = g.owned_hi()[d];
      // The ghost's contribution now belongs to its owner (take clears it, also where there is no
      // neighbour to send it to); the ghost copy is refreshed by a forward copy.
      pack_slab(g, lo, hi, d, shift, out,
                [&](GridNode &n, std::vector<double> &rec) { return take(n, rec) && to[side] != MPI_PROC_NULL; });
    }
    swap_buffers(dec_.comm, to, from, send_, recv_);
    for_each_record(recv_, record, [&](int i, int j, int k, const double *in) {
      if (!g.in_box(i, j, k)) throw DomainError("MPM grid: a neighbour sent ghost data for a node outside this rank's box");
      add(g.touch(i, j, k), in);
    });
  }
}

// Reverse order of reverse_sweeps: sweep d sends owned-along-d nodes within the ghost width of the face,
// including ghosts received along earlier-swept axes, so that corners are filled too.
// Within an axis the two sides are again disjoint: owned nodes are sent, ghosts receive.
template <class Put, class Get>
void GridExchange::forward_sweeps(SparseGrid &g, int record, Put &&put, Get &&get) {
  const int w = g.ghost_nodes();
  for (int d = 2; d >= 0; --d) {
    if (dec_.neighbor[d][0] == MPI_PROC_NULL && dec_.neighbor[d][1] == MPI_PROC_NULL) continue;
    const int to[2] = {dec_.neighbor[d][0], dec_.neighbor[d][1]}, from[2] = {dec_.neighbor[d][1], dec_.neighbor[d][0]};
    for (int side = 0; side < 2; ++side) {
      std::vector<double> &out = send_[side];
      out.clear();
      if (to[side] == MPI_PROC_NULL) continue;
      const int shift = wrap_shift(dec_, g, d, side);
      // Owned nodes within w of the face along d, owned along the axes swept before, the box elsewhere.
      std::array<int, 3> lo = g.box_lo(), hi = g.box_hi();
      for (int e = 0; e < d; ++e) {
        lo[e] = g.owned_lo()[e];
        hi[e] = g.owned_hi()[e];
      }
      if (side == 0) {
        lo[d] = g.owned_lo()[d];
        hi[d] = std::min(g.owned_lo()[d] + w, g.owned_hi()[d]);
      } else {
        lo[d] = std::max(g.owned_hi()[d] - w, g.owned_lo()[d]);
        hi[d] = g.owned_hi()[d];
      }
      pack_slab(g, lo, hi, d, shift, out, put);
    }
    swap_buffers(dec_.comm, to, from, send_, recv_);
    for_each_record(recv_, record, [&](int i, int j, int k, const double *in) {
      if (g.in_box(i, j, k)) get(g.touch(i, j, k), in);  // else beyond this rank's ghost layer
    });
  }
}

void GridExchange::reverse_sum(SparseGrid &g) {
  reverse_sweeps(
      g, 7,
      [](GridNode &n, std::vector<double> &out) {
        if (n.mass == 0.0 && n.force[0] == 0.0 && n.force[1] == 0.0 && n.force[2] == 0.0) return false;
        out.insert(out.end(), {n.mass, n.momentum[0], n.momentum[1], n.momentum[2], n.force[0], n.force[1], n.force[2]});
        n.mass = 0.0;
        n.momentum[0] = n.momentum[1] = n.momentum[2] = 0.0;
        n.force[0] = n.force[1] = n.force[2] = 0.0;
        return true;
      },
      [](GridNode &n, const double *in) {
        n.mass += in[0];
        for (int c = 0; c < 3; ++c) {
          n.momentum[c] += in[1 + c];
          n.force[c] += in[4 + c];
        }
      });
}

void GridExchange::forward_copy(SparseGrid &g) {
  forward_sweeps(
      g, 7,
      [](GridNode &n, std::vector<double> &out) {
        if (n.mass == 0.0) return false;
        out.insert(out.end(), {n.mass, n.velocity[0], n.velocity[1], n.velocity[2], n.velocity_old[0],
                               n.velocity_old[1], n.velocity_old[2]});
        return true;
      },
      [](GridNode &n, const double *in) {
        n.mass = in[0];
        for (int c = 0; c < 3; ++c) {
          n.velocity[c] = in[1 + c];
          n.velocity_old[c] = in[4 + c];
        }
      });
}

void GridExchange::reverse_sum_slots(SparseGrid &g, int first, int count) {
  reverse_sweeps(
      g, count,
      [first, count](GridNode &n, std::vector<double> &out) {
        double *s = node_slots(n) + first;
        bool any = false;
        for (int c = 0; c < count; ++c) any |= s[c] != 0.0;
        if (!any) return false;
        out.insert(out.end(), s, s + count);
        for (int c = 0; c < count; ++c) s[c] = 0.0;
        return true;
      },
      [first, count](GridNode &n, const double *in) {
        double *s = node_slots(n) + first;
        for (int c = 0; c < count; ++c) s[c] += in[c];
      });
}

void GridExchange::forward_copy_slots(SparseGrid &g, int first, int count) {
  forward_sweeps(
      g, count,
      [first, count](GridNode &n, std::vector<double> &out) {
        const double *s = node_slots(n) + first;
        out.insert(out.end(), s, s + count);
        return true;
      },
      [first, count](GridNode &n, const double *in) {
        double *s = node_slots(n) + first;
        for (int c = 0; c < count; ++c) s[c] = in[c];
      });
}

}  // namespace mpm
