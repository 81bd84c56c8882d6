//! Numerics of the Gordin–Kopysov strapdown inertial navigation system.
//!
//! The modules follow the seven blocks of the paper's Fig. 2 (see `docs/architecture.md` and
//! the model description, `docs/model.md`):
//!
//! | block | module |
//! |---|---|
//! | 1, 2: ω, ω̇ and W from the deflection angles | [`sensors`] (forward physics), [`compensation`] (inversion) |
//! | 3: attitude | [`attitude`] |
//! | 4: acceleration, velocity, position | [`navigation`] |
//! | 5, 6: launch ↔ planetocentric frame, height | [`earth::frames`], [`earth::ellipsoid`] |
//! | 7: gravity and figure of the Earth | [`earth::gravity`], [`earth::ellipsoid`] |
//!
//! [`computer`] chains the blocks into the streaming `NavigationComputer`, and [`truth`] gives
//! exact reference motions for testing it; [`evaluation`] has the per-sample numerics of a Monte
//! Carlo run's evaluation (pick-off errors, errors against the truth).
//!
//! Units are SI throughout; every quantity's name carries its unit and, for vectors, its frame
//! (`r_p_m` is a position in the planetocentric frame in metres). Without the default `std`
//! feature the crate is `no_std` and takes its scalar math from `libm`; the `alloc` feature (implied
//! by `std`) adds the spherical-harmonic gravity field, whose coefficients live on the heap.
#![cfg_attr(not(feature = "std"), no_std)]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod attitude;
pub mod compensation;
pub mod computer;
pub mod earth;
pub mod evaluation;
pub mod flags;
pub mod math;
pub mod navigation;
pub mod sensors;
pub mod truth;

pub use math::{Mat3, Vec3};
