//! Scalar math that works the same with and without `std`, and the vector types of the crate.
//!
//! With `std` the platform's libm is used (it is what `f64::sin` calls); without it the pure-Rust
//! `libm` crate. Every numerical module calls these instead of the inherent `f64` methods so the
//! crate builds as `no_std`. The inlined fdlibm kernels of the hot loops are in [`fdlibm`].

pub mod fdlibm;

pub use fdlibm::{fast_atan2, fast_sin_cos};

/// A 3-vector of `f64`; its frame and unit are carried by the name of the variable.
pub type Vec3 = nalgebra::Vector3<f64>;
/// A 3×3 matrix of `f64`; a frame matrix's name says which frames it maps between (`m_lp`: L to P).
pub type Mat3 = nalgebra::Matrix3<f64>;

macro_rules! unary {
    ($($name:ident),* $(,)?) => {
        $(
            #[doc = concat!("`", stringify!($name), "` of an `f64`, from std or libm.")]
            #[inline(always)]
            pub fn $name(x: f64) -> f64 {
                #[cfg(feature = "std")]
                {
                    x.$name()
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$name(x)
                }
            }
        )*
    };
}

unary!(sin, cos, tan, asin, acos, atan, sqrt, cbrt);

/// `atan2(y, x)`, from std or libm.
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2(y, x)
    }
}

/// `x` rounded to the nearest integer, ties to even (numpy's `round`), from std or libm.
#[inline(always)]
pub fn round_ties_even(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.round_ties_even()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::rint(x)
    }
}

/// `(sin x, cos x)`, from std or libm.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(feature = "std")]
    {
        x.sin_cos()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sincos(x)
    }
}

/// `hypot(x, y)` without overflow, from std or libm.
#[inline(always)]
pub fn hypot(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.hypot(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::hypot(x, y)
    }
}
