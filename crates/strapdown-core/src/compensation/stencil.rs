//! Derivatives of uniformly sampled signals by local polynomial (Lagrange) stencils of up to five
//! nodes centred on the target sample, `stride` samples apart: exact for polynomials of degree 4
//! inside a run, of degree 2 or 3 near its ends. A stencil is a fixed finite impulse response, so
//! the estimate is stable at every sampling rate (no feedback of earlier estimates).
//!
//! The stride keeps the node spacing from shrinking without bound at high sampling rates, where
//! round-off in a second derivative grows as 1/spacing²: the compensator picks it so the spacing
//! is at least [`MIN_NODE_SPACING_S`].
//!
//! [`Differentiator`] is the streaming form: it holds the last 4·stride + 1 samples and, for
//! sample m, returns the value and first and second derivatives at sample m − 2·stride (a fixed
//! latency of 2·stride samples); [`Differentiator::drain`] returns the rest with one-sided
//! stencils.

use crate::flags;

/// Half-width of the centred stencil in nodes.
pub const HALF_WIDTH: usize = 2;
const WIDTH: usize = 2 * HALF_WIDTH + 1;
/// Largest stride (samples between stencil nodes) a differentiator supports.
pub const MAX_STRIDE: usize = 16;
const RING: usize = 2 * HALF_WIDTH * MAX_STRIDE + 1;
/// Smallest node spacing the compensator aims at (s): 0.1 ms, so sampling above 10 kHz spreads
/// the stencil nodes over several samples.
pub const MIN_NODE_SPACING_S: f64 = 1e-4;

/// The stride for samples `sample_interval_s` apart: the smallest giving a node spacing of at
/// least [`MIN_NODE_SPACING_S`] (rounded to the nearest sample), within 1..=[`MAX_STRIDE`].
pub fn stride_for(sample_interval_s: f64) -> usize {
    let ratio = MIN_NODE_SPACING_S / sample_interval_s + 0.5;
    if ratio >= MAX_STRIDE as f64 {
        MAX_STRIDE
    } else {
        (ratio as usize).max(1)
    }
}

/// Weights, in sample units, of the first and second derivative at offset 0 of the Lagrange
/// polynomial through the nodes `lo..=hi` (offsets from the target, lo ≤ 0 ≤ hi).
fn lagrange_derivative_weights(lo: i32, hi: i32) -> ([f64; WIDTH], [f64; WIDTH]) {
    let mut first = [0.0; WIDTH];
    let mut second = [0.0; WIDTH];
    for m in lo..=hi {
        // Coefficients of ∏_{l≠m} (x − x_l)/(x_m − x_l), lowest power first.
        let mut coefficients = [0.0; WIDTH];
        coefficients[0] = 1.0;
        for l in lo..=hi {
            if l == m {
                continue;
            }
            let scale = 1.0 / f64::from(m - l);
            let root = f64::from(l);
            let mut next = [0.0; WIDTH];
            for p in 0..WIDTH {
                next[p] -= root * coefficients[p] * scale;
                if p + 1 < WIDTH {
                    next[p + 1] += coefficients[p] * scale;
                }
            }
            coefficients = next;
        }
        let node = (m - lo) as usize;
        first[node] = coefficients[1];
        second[node] = 2.0 * coefficients[2];
    }
    (first, second)
}

/// The marks a sample takes from every node of its stencil: its derivative rests on their values
/// (`INVALID_INPUT`, `SINGULAR`, `EDGE_WINDOW`, and `SATURATED`: an angle at its stop is not
/// the motion's, so a derivative through it is off, by up to 2 m/s² in W and 0.09 rad/s in ω
/// just before an element hits its stop), or it lies within a stencil's reach of a pendulum
/// stuck by friction, where the angle stencils straddle the jump in φ̈ (`FRICTION_BAND`); with
/// the instrument bits of those marks, so the derivatives say which instrument they rest on.
const INHERITED: u32 = flags::INVALID_INPUT
    | flags::SINGULAR
    | flags::EDGE_WINDOW
    | flags::FRICTION_BAND
    | flags::SATURATED
    | flags::INSTRUMENT_BITS;

/// A sample leaving a [`Differentiator`]: the payload and value pushed with it, the derivatives of
/// the value, and its flags (with the [`INHERITED`] marks of any stencil node, and `EDGE_WINDOW`
/// when the stencil was one-sided).
#[derive(Debug, Clone, Copy)]
pub struct Derived<P, const N: usize> {
    /// What was pushed with the sample.
    pub payload: P,
    /// The sample's value.
    pub value: [f64; N],
    /// First time derivative of the value (unit of the value per second).
    pub first: [f64; N],
    /// Second time derivative (unit of the value per second squared).
    pub second: [f64; N],
    /// Flags of the sample.
    pub flags: u32,
}

#[derive(Debug, Clone, Copy)]
struct Slot<P, const N: usize> {
    payload: P,
    value: [f64; N],
    flags: u32,
}

/// Streaming differentiator of an N-component signal sampled every `sample_interval_s`, carrying
/// a payload of type `P` alongside each sample. Holds its samples in a fixed ring; allocates
/// nothing.
#[derive(Debug, Clone)]
pub struct Differentiator<P, const N: usize> {
    ring: [Slot<P, N>; RING],
    stride: usize,
    pushed: usize,
    emitted: usize,
    /// `[lo + 2][hi]` → first-derivative weights (per second) of nodes lo..=hi.
    first_weights: [[[f64; WIDTH]; HALF_WIDTH + 1]; HALF_WIDTH + 1],
    /// Same for the second derivative (per second squared).
    second_weights: [[[f64; WIDTH]; HALF_WIDTH + 1]; HALF_WIDTH + 1],
    /// 1/(12 Δ) and 1/(12 Δ²) for the centred stencil, Δ the node spacing (s).
    centred_scales: (f64, f64),
}

impl<P: Copy + Default, const N: usize> Differentiator<P, N> {
    /// A differentiator for samples `sample_interval_s` apart (s, > 0) with nodes `stride`
    /// samples apart (clamped to 1..=[`MAX_STRIDE`]).
    pub fn new(sample_interval_s: f64, stride: usize) -> Self {
        let stride = stride.clamp(1, MAX_STRIDE);
        let spacing_s = sample_interval_s * stride as f64;
        let mut first_weights = [[[0.0; WIDTH]; HALF_WIDTH + 1]; HALF_WIDTH + 1];
        let mut second_weights = first_weights;
        for lo_index in 0..=HALF_WIDTH {
            for hi in 0..=HALF_WIDTH {
                let lo = lo_index as i32 - HALF_WIDTH as i32;
                let (first, second) = lagrange_derivative_weights(lo, hi as i32);
                for node in 0..WIDTH {
                    first_weights[lo_index][hi][node] = first[node] / spacing_s;
                    second_weights[lo_index][hi][node] = second[node] / (spacing_s * spacing_s);
                }
            }
        }
        Self {
            ring: [Slot {
                payload: P::default(),
                value: [0.0; N],
                flags: 0,
            }; RING],
            stride,
            pushed: 0,
            emitted: 0,
            first_weights,
            second_weights,
            centred_scales: (
                1.0 / (12.0 * spacing_s),
                1.0 / (12.0 * spacing_s * spacing_s),
            ),
        }
    }

    /// Forgets every sample, ready for a new run.
    pub fn reset(&mut self) {
        self.pushed = 0;
        self.emitted = 0;
    }

    /// Samples between a push and the output for that sample: 2·stride.
    pub fn latency_samples(&self) -> usize {
        HALF_WIDTH * self.stride
    }

    /// Takes sample m; returns sample m − 2·stride with its derivatives once there is one.
    #[inline(always)]
    pub fn push(&mut self, payload: P, value: [f64; N], flags: u32) -> Option<Derived<P, N>> {
        self.ring[self.pushed % RING] = Slot {
            payload,
            value,
            flags,
        };
        self.pushed += 1;
        if self.pushed > self.latency_samples() {
            Some(self.emit(HALF_WIDTH))
        } else {
            None
        }
    }

    /// After the last push: returns the samples not yet returned, one per call, then `None` (and
    /// the differentiator is empty, ready for a new run).
    pub fn drain(&mut self) -> Option<Derived<P, N>> {
        if self.emitted < self.pushed {
            let ahead = ((self.pushed - 1 - self.emitted) / self.stride).min(HALF_WIDTH);
            Some(self.emit(ahead))
        } else {
            self.reset();
            None
        }
    }

    /// Samples pushed and not yet returned.
    pub fn pending(&self) -> usize {
        self.pushed - self.emitted
    }

    /// Emits the next sample from the nodes `behind` strides before it to `ahead` after it.
    #[inline(always)]
    fn emit(&mut self, ahead: usize) -> Derived<P, N> {
        let target = self.emitted;
        let behind = (target / self.stride).min(HALF_WIDTH);
        if behind == HALF_WIDTH && ahead == HALF_WIDTH {
            return self.emit_centred();
        }
        let first_weights = &self.first_weights[HALF_WIDTH - behind][ahead];
        let second_weights = &self.second_weights[HALF_WIDTH - behind][ahead];
        let mut first = [0.0; N];
        let mut second = [0.0; N];
        let mut inherited = 0;
        for node in 0..=(behind + ahead) {
            let slot = &self.ring[(target + node * self.stride - behind * self.stride) % RING];
            inherited |= slot.flags & INHERITED;
            for c in 0..N {
                first[c] += first_weights[node] * slot.value[c];
                second[c] += second_weights[node] * slot.value[c];
            }
        }
        let centre = &self.ring[target % RING];
        let edge = if behind == HALF_WIDTH && ahead == HALF_WIDTH {
            0
        } else {
            flags::EDGE_WINDOW
        };
        self.emitted += 1;
        Derived {
            payload: centre.payload,
            value: centre.value,
            first,
            second,
            flags: centre.flags | inherited | edge,
        }
    }
}

impl<P: Copy + Default, const N: usize> Differentiator<P, N> {
    /// [`emit`](Self::emit) with the centred stencil, the case of every sample but the first and
    /// last 2·stride: the classical weights (1, −8, 0, 8, −1)/12 and (−1, 16, −30, 16, −1)/12
    /// applied by their symmetry, a third of the general loop's work.
    #[inline(always)]
    fn emit_centred(&mut self) -> Derived<P, N> {
        let first_node = self.emitted - HALF_WIDTH * self.stride;
        let node = |offset: usize| &self.ring[(first_node + offset * self.stride) % RING];
        let nodes = [node(0), node(1), node(2), node(3), node(4)];
        let mut inherited = 0;
        for slot in nodes {
            inherited |= slot.flags & INHERITED;
        }
        let [far_behind, near_behind, centre, near_ahead, far_ahead] = nodes;
        let (first_scale, second_scale) = self.centred_scales;
        let mut first = [0.0; N];
        let mut second = [0.0; N];
        for c in 0..N {
            let (outer_difference, inner_difference) = (
                far_ahead.value[c] - far_behind.value[c],
                near_ahead.value[c] - near_behind.value[c],
            );
            let (outer_sum, inner_sum) = (
                far_ahead.value[c] + far_behind.value[c],
                near_ahead.value[c] + near_behind.value[c],
            );
            first[c] = (8.0 * inner_difference - outer_difference) * first_scale;
            second[c] = (16.0 * inner_sum + (-30.0 * centre.value[c] - outer_sum)) * second_scale;
        }
        let derived = Derived {
            payload: centre.payload,
            value: centre.value,
            first,
            second,
            flags: centre.flags | inherited,
        };
        self.emitted += 1;
        derived
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centred_weights_are_the_classical_five_point_stencil() {
        let (first, second) = lagrange_derivative_weights(-2, 2);
        let expected_first = [1.0 / 12.0, -8.0 / 12.0, 0.0, 8.0 / 12.0, -1.0 / 12.0];
        let expected_second = [
            -1.0 / 12.0,
            16.0 / 12.0,
            -30.0 / 12.0,
            16.0 / 12.0,
            -1.0 / 12.0,
        ];
        for node in 0..WIDTH {
            assert!((first[node] - expected_first[node]).abs() < 1e-14);
            assert!((second[node] - expected_second[node]).abs() < 1e-14);
        }
    }

    /// Every stencil with at least three nodes differentiates a quadratic exactly, centred or not.
    #[test]
    fn quadratic_is_differentiated_exactly_everywhere() {
        let h = 1e-3;
        let f = |t: f64| 0.3 - 2.0 * t + 5.0 * t * t;
        let mut d = Differentiator::<usize, 1>::new(h, 1);
        let mut seen = 0;
        let mut check = |out: Derived<usize, 1>| {
            let t = out.payload as f64 * h;
            assert!((out.first[0] - (-2.0 + 10.0 * t)).abs() < 1e-9, "{out:?}");
            assert!((out.second[0] - 10.0).abs() < 1e-6, "{out:?}");
            assert_eq!(
                out.flags & flags::EDGE_WINDOW != 0,
                out.payload < 2 || out.payload > 7
            );
            seen += 1;
        };
        for n in 0..10 {
            if let Some(out) = d.push(n, [f(n as f64 * h)], 0) {
                check(out);
            }
        }
        while let Some(out) = d.drain() {
            check(out);
        }
        assert_eq!(seen, 10);
    }

    #[test]
    fn invalid_sample_marks_every_stencil_that_uses_it() {
        let mut d = Differentiator::<usize, 1>::new(0.01, 1);
        let mut marked = [false; 12];
        for n in 0..12 {
            let flags = if n == 6 { flags::INVALID_INPUT } else { 0 };
            if let Some(out) = d.push(n, [n as f64], flags) {
                marked[out.payload] = out.flags & flags::INVALID_INPUT != 0;
            }
        }
        while let Some(out) = d.drain() {
            marked[out.payload] = out.flags & flags::INVALID_INPUT != 0;
        }
        let expected: [bool; 12] = core::array::from_fn(|n| (4..=8).contains(&n));
        assert_eq!(marked, expected);
    }

    /// A sample at a stop (issue 12): every derivative whose stencil reaches it rests on an angle
    /// the instrument did not follow, so those samples are marked too.
    #[test]
    fn saturated_sample_marks_every_stencil_that_uses_it() {
        let mut d = Differentiator::<usize, 1>::new(0.01, 1);
        let mut marked = [false; 12];
        for n in 0..12 {
            let flags = if n == 6 { flags::SATURATED } else { 0 };
            if let Some(out) = d.push(n, [n as f64], flags) {
                marked[out.payload] = out.flags & flags::SATURATED != 0;
            }
        }
        while let Some(out) = d.drain() {
            marked[out.payload] = out.flags & flags::SATURATED != 0;
        }
        let expected: [bool; 12] = core::array::from_fn(|n| (4..=8).contains(&n));
        assert_eq!(marked, expected);
    }

    /// With a stride the nodes are `stride` samples apart: still exact for a quartic, and the
    /// latency is 2·stride samples.
    #[test]
    fn strided_stencil_differentiates_a_quartic_with_its_latency() {
        let h = 1e-5;
        let f = |t: f64| 1.0 + t - 3.0 * t * t + 40.0 * t * t * t - 500.0 * t * t * t * t;
        let df = |t: f64| 1.0 - 6.0 * t + 120.0 * t * t - 2000.0 * t * t * t;
        let d2f = |t: f64| -6.0 + 240.0 * t - 6000.0 * t * t;
        assert_eq!(stride_for(h), 10);
        assert_eq!(stride_for(1e-3), 1);
        let mut d = Differentiator::<usize, 1>::new(h, stride_for(h));
        assert_eq!(d.latency_samples(), 20);
        let mut outputs = 0;
        for n in 0..200 {
            if let Some(out) = d.push(n, [f(n as f64 * h)], 0) {
                assert_eq!(out.payload + 20, n);
                outputs += 1;
                if out.flags & flags::EDGE_WINDOW == 0 {
                    let t = out.payload as f64 * h;
                    assert!((out.first[0] - df(t)).abs() < 1e-8, "{out:?}");
                    assert!((out.second[0] - d2f(t)).abs() < 1e-3, "{out:?}");
                } else {
                    assert!(out.payload < 20);
                }
            }
        }
        while d.drain().is_some() {
            outputs += 1;
        }
        assert_eq!(outputs, 200);
    }
}
