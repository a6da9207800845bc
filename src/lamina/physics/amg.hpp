#pragma once
/// Aggregation algebraic multigrid for the 3×3-block SPD systems of the implicit step, used as
/// a PCG preconditioner (one symmetric V-cycle per application).
///
/// Setup comes in two parts. The structural part, once per sparsity pattern, aggregates the
/// node graph greedily (in node order, so it is deterministic) level after level and lays out
/// the coarse patterns and the index lists of the Galerkin products. The numeric part, every
/// solve, builds the tentative prolongation P from the near-null space — the three
/// translations and, optionally, the three rotations about the current positions, which a
/// sagging sheet bends into nearly for free — orthonormalised per aggregate, forms
/// A_c = Pᵀ A P level by level (with AmgOptions::smoothed, P = (I − ωD⁻¹A)·T is the
/// tentative T smoothed once, so P and A_c are wider), inverts the smoother's diagonal blocks
/// and factors the coarsest operator densely. With rotations a coarse node carries six unknowns,
/// stored as two consecutive 3×3 block rows.
///
/// The fine level is A restricted to the aggregation graph (Ã, dropped blocks lumped onto the
/// diagonal so Ã ⪰ A): the V-cycle approximates Ã⁻¹ at half the cost of sweeping A's hinge
/// stencil. Fixed nodes get zero rows of P, so each coarse operator is the Galerkin product
/// of the free block Ã_ff, the part PCG actually solves; coarse unknowns left with a zero column
/// (an aggregate of fixed nodes, or a rotation an aggregate too small to carry) get a decoupled
/// unit diagonal.
///
/// Every loop writes whole rows and every sum runs in a fixed order, so the result is the same
/// bits for any thread count. apply() allocates nothing.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Dense>
#include <array>
#include <utility>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/physics/block_matrix.hpp"
#include "lamina/physics/pcg.hpp"

namespace lamina {

struct AmgOptions {
  enum class Smoother {
    GaussSeidel,  ///< multicoloured block Gauss–Seidel: forward before, backward after
    Jacobi,       ///< damped block-Jacobi
  };
  int coarse_size = 96;  ///< stop coarsening once a level has at most this many block rows
  bool rotations =
      false;  ///< add rotations to the near-null space (fewer iterations, dearer setup)
  int max_levels = 12;
  Smoother smoother = Smoother::GaussSeidel;
  int sweeps = 2;              ///< smoothing sweeps before and after the coarse correction
  double jacobi_weight = 0.6;  ///< damping of the Jacobi smoother
  /// Scale of the coarse-grid correction; piecewise-constant prolongation underestimates
  /// smooth errors, and over-correcting (1 < s < 2) keeps the V-cycle SPD.
  double coarse_scale = 1.0;
  /// Smoothed aggregation: P = (I − ω D⁻¹A) T with ω = prolongation_weight / ρ(D⁻¹A), so
  /// coarse basis functions overlap and carry rotations and bending the piecewise-constant T
  /// misses (fewer iterations, a wider coarse stencil).
  bool smoothed = false;
  double prolongation_weight = 4.0 / 3.0;
  /// Relax the node groups given to setup_structure together on level 0 (false: node by
  /// node, as without groups).
  bool relax_groups = true;
  /// Put each node group given to setup_structure into one level-0 aggregate, so the coarse
  /// levels see one unknown per vertex however many layers share it (false: nodes aggregate
  /// one by one, and the two layers' copies of a vertex often land in different aggregates).
  bool aggregate_groups = true;
};

class Amg final : public Preconditioner {
 public:
  explicit Amg(AmgOptions options = {});

  /// Structural setup for A's pattern (|N| block rows), aggregating the graph of node pairs
  /// `edges` (pairs of distinct nodes in [0, |N|), any order, duplicates allowed). Passing
  /// the membrane edges rather than A's full pattern (which also holds hinge diagonals) keeps
  /// aggregates compact.
  void setup_structure(const BlockMatrix& A, const std::vector<std::pair<int, int>>& edges);
  /// As above, and the level-0 Gauss–Seidel relaxes each of `groups` (disjoint lists of at
  /// least two and at most kMaxGroup nodes, coupled along `edges`) as one block: its nodes'
  /// unknowns are solved together against the rest. For nodes joined by stiff springs (the
  /// layers at one vertex), which a node-by-node sweep can hardly move apart from each other.
  void setup_structure(const BlockMatrix& A, const std::vector<std::pair<int, int>>& edges,
                       const std::vector<std::vector<int>>& groups);
  static constexpr int kMaxGroup = 32;
  /// As above, aggregating the graph of A's off-diagonal blocks.
  void setup_structure(const BlockMatrix& A);

  /// Numeric setup from A's current values (same pattern as in setup_structure), the fixed
  /// mask (|N| entries) and the node positions that span the rotations (|N|×3; unused, and may
  /// be empty, without options().rotations). The V-cycle runs on a copy of A reduced to the
  /// aggregation graph's pattern (dropped blocks lumped onto the diagonal), not on A itself.
  void setup_numeric(const BlockMatrix& A, const std::vector<char>& fixed,
                     const Points3& positions);

  /// Refreshes level 0 (the filtered A and its smoother) from A's current values and keeps
  /// the coarse levels of the last setup_numeric, whose fixed mask must equal `fixed`: a
  /// cheaper preconditioner for a matrix that changed little since (still SPD for small
  /// changes; PCG's result does not depend on it beyond the iteration count).
  void refresh_fine(const BlockMatrix& A, const std::vector<char>& fixed);

  /// z = V(r): one V-cycle from a zero guess; vectors of length 3·|N|, zero on fixed rows.
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const override;

  int num_levels() const { return static_cast<int>(levels_.size()); }
  /// Block rows of level l (0 = the fine matrix).
  int level_size(int l) const { return levels_[static_cast<std::size_t>(l)].n; }
  const AmgOptions& options() const { return options_; }

 private:
  /// The structure; with `group_of` (|N|, each node's group or −1), a group's nodes share
  /// one level-0 aggregate.
  void setup_structure(const BlockMatrix& A, const std::vector<std::pair<int, int>>& edges,
                       const std::vector<int>* group_of);
  using Mat36 = Eigen::Matrix<double, 3, 6>;
  struct Level {
    int n = 0;          ///< block rows
    int per_super = 1;  ///< consecutive block rows per graph node (1 on level 0, else 1 or 2)
    BlockMatrix A;      ///< the level operator (on level 0, A filtered to the graph's pattern)
    std::vector<char> fixed;               ///< |n|; all zero below level 0
    std::vector<Vec3> dead;                ///< |n| 1 on unknowns whose column of P is zero
    std::vector<Mat3> dinv;                ///< inverted diagonal blocks, zero on fixed rows
    std::vector<std::vector<int>> colors;  ///< block rows per colour, for Gauss–Seidel
    // The Gauss–Seidel smoother's copy of A, its rows in sweep order: colour after colour (on
    // level 0 with groups, unit colour after unit colour, a group's members together), so a
    // sweep reads it front to back. The rows of one colour lie all over A, and jumping between
    // them defeats the hardware's read-ahead: on a synthetic matrix of 25 K block rows, one
    // sweep colour by colour took 2.5–3× as long as over the same rows stored in that order
    // (1.45× at 5 K rows). Same rows, same bits. The residual of the V-cycle reads it too.
    SweepMatrix S;
    std::vector<int> order;        ///< block row of A of each row of S
    std::vector<int> color_start;  ///< colour c: rows [color_start[c], color_start[c + 1]) of S
    std::vector<Mat36> B;          ///< |n| rows of the near-null space
    // Transfer to the next level (empty on the coarsest).
    std::vector<int> aggregate;              ///< |n| aggregate of each block row
    std::vector<int> member_start, members;  ///< aggregate → its block rows, increasing
    std::vector<Mat36> T;  ///< |n| rows of the tentative prolongation (3·nb columns used)
    // P, sparse: row i has entries e in [p_start[i], p_start[i+1]) on aggregates p_agg[e],
    // each a 3×3nb block (9·nb doubles in p_val). Unsmoothed, the one entry is T's row.
    std::vector<int> p_start, p_agg, p_row;
    std::vector<int> tent_slot;           ///< per block k of A: P entry of its row on agg(column)
    std::vector<int> pt_start, pt_entry;  ///< aggregate J → P entries on J, by row
    // A·P, sparse by rows as P; ap_dest lists, per row, the A·P entry of every (block k,
    // P entry of column(k)) product in loop order.
    std::vector<int> ap_start, ap_agg, ap_dest_start, ap_dest;
    // Coarse blocks of Pᵀ(A·P): per aggregate J, for every (P entry on J, A·P entry of its
    // row), the nb·nb coarse block indices; ac_start is per J.
    std::vector<int> ac_start, ac_dest;
    std::vector<double> p_val, ap_val;
    // Work vectors (3n); b and x of level 0 are the caller's r and z.
    mutable Eigen::VectorXd b, x, r;
  };

  // Steps of setup_structure, one level l (fine level f, next level c, nc aggregates, nb
  // block rows per aggregate) at a time.
  /// Level 0's pattern (A restricted to `edges`) and fine_map_.
  void build_fine_level(const BlockMatrix& A, const std::vector<std::pair<int, int>>& edges);
  /// Zeroes f's per-row arrays (dead only if unset) and work vectors and colours its
  /// operator Af.
  static void reset_level(Level& f, const BlockMatrix& Af);
  /// f.member_start and f.members from f.aggregate.
  static void list_members(Level& f, int nc);
  /// The pattern of P (p_start, p_agg, p_row, tent_slot) and of its transpose.
  void build_prolongation_pattern(Level& f, const BlockMatrix& Af, int nc) const;
  /// The pattern of A·P (ap_start, ap_agg, ap_dest_start, ap_dest).
  static void build_product_pattern(Level& f, const BlockMatrix& Af, int nc);
  /// The pattern of c.A = Pᵀ(A·P) (c.n set).
  static void build_coarse_pattern(const Level& f, int nc, int nb, Level& c);
  /// f.ac_start and f.ac_dest: the block of c.A each product of Pᵀ(A·P) lands in.
  static void locate_coarse_products(Level& f, const Level& c, int nc, int nb);

  // Steps of setup_numeric.
  /// Level 0's fixed mask and near-null space B from the node positions (|N|×3).
  void set_near_null_space(const std::vector<char>& fixed, const Points3& positions);
  /// Level l's unit diagonal on dead unknowns, smoother rows and inverted diagonal blocks.
  void setup_smoother(int l);
  /// The tentative prolongation T of level l and the near-null space B of level l + 1.
  void tentative_prolongation(int l);
  /// The dense Cholesky factorisation of the coarsest level.
  void factor_coarsest();

  template <int NB>
  void numeric_transfer(int l);
  template <int NB>
  void restrict_residual(int l) const;
  template <int NB>
  void prolong_correction(int l, Eigen::VectorXd& x) const;
  /// Level l's rows in the smoother's order where the level keeps that copy (S), else in
  /// their own: the block row of the k-th, and the k-th times x.
  Eigen::Index sweep_row(int l, Eigen::Index k) const;
  Vec3 sweep_product(int l, Eigen::Index k, const Eigen::VectorXd& x) const;
  double spectral_radius(int l) const;
  const BlockMatrix& matrix(int l) const;
  void fill_fine(const BlockMatrix& A, const std::vector<char>& fixed);
  void gather_smoothing_rows(int l);
  void cycle(int l, const Eigen::VectorXd& b, Eigen::VectorXd& x) const;
  void smooth(int l, const Eigen::VectorXd& b, Eigen::VectorXd& x, bool forward) const;
  void smooth_units(const Eigen::VectorXd& b, Eigen::VectorXd& x, bool forward) const;
  void coarse_solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;
  void invert_groups();

  // Level-0 groups (setup_structure with groups): their nodes, increasing; per group the
  // level-0 block index of every (p, q) member pair, row-major (−1 where not coupled); the
  // inverse of the group's free diagonal block (zero rows and columns on fixed nodes); and
  // the colours of the smoothing units, a unit being a node (≥ 0) or a group g (−1 − g).
  std::vector<std::vector<int>> group_nodes_;
  std::vector<std::vector<int>> group_blocks_;
  std::vector<Eigen::MatrixXd> group_inv_;  ///< per group of more than two nodes
  // Two-node groups (the two layers of a vertex), flat for the smoother: per group its nodes
  // i, j and the blocks A_ij, A_ji (nodes −1 for larger groups), and 36 doubles of inverse.
  std::vector<std::array<int, 4>> pair_;
  std::vector<double> pair_inv_;
  std::vector<std::vector<int>> unit_colors_;
  std::vector<std::vector<int>> unit_rows_;  ///< per unit of unit_colors_, its first row of S

  AmgOptions options_;
  std::vector<Level> levels_;
  std::vector<int> fine_map_;  ///< block of the caller's A → block of level 0, or −1 if dropped
  Eigen::MatrixXd coarse_dense_;
  Eigen::LLT<Eigen::MatrixXd> coarse_llt_;
  bool coarse_ok_ = false;  ///< false if the coarsest factorisation failed (block-Jacobi then)
};

}  // namespace lamina
