#pragma once
/// When the velocity solve may keep the multigrid's coarse levels of an earlier substep
/// (solver.reuse_coarse_levels; docs/performance.md). The levels are built afresh every
/// kCoarseLevelPeriod substeps of the run, counted from its start, and on every frame's first
/// substep. Checkpoints fall between frames, so a resumed run builds them where the
/// uninterrupted run did; and runs at the same Δt whose frames hold a multiple of the period
/// build them on the same substeps, so their frame rate stays only an output rate.

namespace lamina {

/// Substeps one build of the coarse levels serves at most (StepOptions::preconditioner_max_age).
constexpr int kCoarseLevelPeriod = 5;

/// Whether substep `substep_in_frame` of frame `frame` (of `substeps_per_frame`) may reuse
/// the coarse levels; the integrator still rebuilds them when they stop serving.
inline bool may_reuse_coarse_levels(long long frame, int substeps_per_frame, int substep_in_frame) {
  const long long run_substep = frame * substeps_per_frame + substep_in_frame;
  return substep_in_frame > 0 && run_substep % kCoarseLevelPeriod != 0;
}

}  // namespace lamina
