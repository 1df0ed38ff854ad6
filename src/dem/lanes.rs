//! Packs of `f64` lanes for the contact law: one register of the instruction set `S` that
//! [`pulp`] picked at run time (AVX2, or one lane with [`pulp::Scalar`]), with the
//! arithmetic operators, so that the law is written once, as scalar-looking code, and runs on
//! one contact or on several side by side.
//!
//! Every operation is a correctly rounded IEEE one (no fused multiply-add), so each lane gets
//! exactly the bits the one-lane version gets: the instruction set changes the speed, never the
//! trajectory.

use std::ops::{Add, BitAnd, Div, Mul, Neg, Sub};

use pulp::Simd;

/// One register of `f64` lanes of the instruction set `S`.
#[derive(Debug, Clone, Copy)]
pub struct Lanes<S: Simd>(pub S, pub S::f64s);

/// One comparison result per lane.
#[derive(Debug, Clone, Copy)]
pub struct Mask<S: Simd>(pub S, pub S::m64s);

impl<S: Simd> Lanes<S> {
    /// `x` in every lane.
    #[inline(always)]
    pub fn splat(simd: S, x: f64) -> Self {
        Self(simd, simd.splat_f64s(x))
    }

    /// Square root per lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        Self(self.0, self.0.sqrt_f64s(self.1))
    }

    /// Absolute value per lane.
    #[inline(always)]
    pub fn abs(self) -> Self {
        Self(self.0, self.0.abs_f64s(self.1))
    }

    /// The smaller of two lanes (of two finite numbers).
    #[inline(always)]
    pub fn min(self, other: Self) -> Self {
        Self(self.0, self.0.min_f64s(self.1, other.1))
    }

    /// `self > other` per lane.
    #[inline(always)]
    pub fn gt(self, other: Self) -> Mask<S> {
        Mask(self.0, self.0.greater_than_f64s(self.1, other.1))
    }

    /// `self == other` per lane.
    #[inline(always)]
    pub fn eq(self, other: Self) -> Mask<S> {
        Mask(self.0, self.0.equal_f64s(self.1, other.1))
    }
}

impl<S: Simd> Mask<S> {
    /// True when some lane is set.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.first_true_m64s(self.1) < S::F64_LANES
    }

    /// `if_true` where the lane is set, `if_false` elsewhere.
    #[inline(always)]
    pub fn select(self, if_true: Lanes<S>, if_false: Lanes<S>) -> Lanes<S> {
        // Through the u64 select: pulp's `select_f64s` is only `#[inline]`, and left out of
        // line it loses the instruction set (its blend becomes a call).
        let s = self.0;
        let bits = s.select_u64s(
            self.1,
            s.transmute_u64s_f64s(if_true.1),
            s.transmute_u64s_f64s(if_false.1),
        );
        Lanes(s, s.transmute_f64s_u64s(bits))
    }

    /// Lanes set here and not in `other`.
    #[inline(always)]
    pub fn and_not(self, other: Self) -> Self {
        Self(self.0, self.0.and_m64s(self.1, self.0.not_m64s(other.1)))
    }
}

impl<S: Simd> BitAnd for Mask<S> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, other: Self) -> Self {
        Self(self.0, self.0.and_m64s(self.1, other.1))
    }
}

macro_rules! lanes_binop {
    ($trait:ident, $method:ident, $simd_op:ident) => {
        impl<S: Simd> $trait for Lanes<S> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                Self(self.0, self.0.$simd_op(self.1, other.1))
            }
        }
    };
}

lanes_binop!(Add, add, add_f64s);
lanes_binop!(Sub, sub, sub_f64s);
lanes_binop!(Mul, mul, mul_f64s);
lanes_binop!(Div, div, div_f64s);

impl<S: Simd> Neg for Lanes<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(self.0, self.0.neg_f64s(self.1))
    }
}

/// Dot product of two lane vectors, summed as `a0 b0 + a1 b1 + a2 b2` from the left.
#[inline(always)]
pub fn dot<S: Simd>(a: [Lanes<S>; 3], b: [Lanes<S>; 3]) -> Lanes<S> {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use pulp::{Arch, WithSimd};

    /// Runs `x * y + x / y - sqrt(|x|)` and a select on every lane of the best instruction
    /// set and on one lane, and returns both.
    struct Mix<'a>(&'a [f64], &'a [f64]);
    impl WithSimd for Mix<'_> {
        type Output = Vec<f64>;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Vec<f64> {
            let (xs, _) = S::as_simd_f64s(self.0);
            let (ys, _) = S::as_simd_f64s(self.1);
            let mut out = vec![0.0; self.0.len()];
            let (outs, _) = S::as_mut_simd_f64s(&mut out);
            for ((o, &x), &y) in outs.iter_mut().zip(xs).zip(ys) {
                let (x, y) = (Lanes(simd, x), Lanes(simd, y));
                let v = x * y + x / y - x.abs().sqrt();
                let zero = Lanes::splat(simd, 0.0);
                *o = x.gt(zero).select(v, -v).1;
            }
            out
        }
    }

    #[test]
    fn every_lane_gets_the_bits_of_the_one_lane_code() {
        let xs: Vec<f64> = (0..64).map(|i| (i as f64 - 31.5) * 0.37).collect();
        let ys: Vec<f64> = (0..64).map(|i| 1.0 + (i as f64) * 1e-3).collect();
        let wide = Arch::new().dispatch(Mix(&xs, &ys));
        let one = Mix(&xs, &ys).with_simd(pulp::Scalar::new());
        assert_eq!(wide.len(), 64);
        for (a, b) in wide.iter().zip(&one) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn masks_combine_per_lane() {
        let s = pulp::Scalar::new();
        let (one, two) = (Lanes::splat(s, 1.0), Lanes::splat(s, 2.0));
        assert!(two.gt(one).any());
        assert!(!one.gt(two).any());
        assert!(!(two.gt(one) & one.gt(two)).any());
        assert!(two.gt(one).and_not(one.eq(two)).any());
        assert_eq!(one.eq(one).select(two, one).1, 2.0);
    }
}
