//! Exact reference motions (truth trajectories) from which ω, ω̇ and W follow. Filled in by the
//! truth-trajectory issue.
