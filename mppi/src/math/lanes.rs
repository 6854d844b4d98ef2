//! Numbers for models written once and run over many rollouts per instruction.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign};

use crate::math;

/// Rollouts per [`Lanes`] value: one AVX-512 register of f32, two of AVX2.
pub const LANES: usize = 16;

/// The number type of a model written once for one rollout (`f32`) and for many ([`Lanes`]).
///
/// Constants go on the right of an operator (`x * 3.0`) or through `R::from(3.0)`, since
/// `f32 * R` cannot be required of a generic `R`. In generic code `x.sin()` is this trait's
/// method; on a concrete `f32` it is libm's inherent one, so call `Real::sin(x)` there to get
/// the same numbers as the lanes.
pub trait Real:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + From<f32>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f32, Output = Self>
    + Sub<f32, Output = Self>
    + Mul<f32, Output = Self>
    + Div<f32, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// The result of a comparison: `bool` for `f32`, one flag per lane for [`Lanes`].
    type Mask: Copy + Debug + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask> + Not<Output = Self::Mask>;

    /// sin ([`math::sin`]).
    fn sin(self) -> Self;
    /// cos ([`math::cos`]).
    fn cos(self) -> Self;
    /// sin and cos together ([`math::sincos`]).
    fn sin_cos(self) -> (Self, Self);
    /// e^x ([`math::exp`]).
    fn exp(self) -> Self;
    /// Natural logarithm of a positive normal number ([`math::ln`]).
    fn ln(self) -> Self;
    /// Square root (IEEE, correctly rounded).
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Largest integer not above the value.
    fn floor(self) -> Self;
    /// The smaller of the two; `other` when they compare equal or either is NaN.
    fn min(self, other: Self) -> Self;
    /// The larger of the two; `other` when they compare equal or either is NaN.
    fn max(self, other: Self) -> Self;
    /// Limited to `[lo, hi]` (for `lo <= hi`); NaN stays NaN.
    fn clamp(self, lo: f32, hi: f32) -> Self;
    /// `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other`.
    fn le(self, other: Self) -> Self::Mask;
    /// `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self >= other`.
    fn ge(self, other: Self) -> Self::Mask;
    /// `if_true` where `mask` holds, else `if_false`.
    fn select(mask: Self::Mask, if_true: Self, if_false: Self) -> Self;
}

/// Compare-and-select minimum, the same on every instruction set (unlike `f32::min`, whose
/// choice between -0 and +0 is unspecified).
#[inline(always)]
fn min1(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

#[inline(always)]
fn max1(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

impl Real for f32 {
    type Mask = bool;
    #[inline(always)]
    fn sin(self) -> Self {
        math::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        math::cos(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        math::sincos(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        math::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        math::ln(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        math::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn floor(self) -> Self {
        f32::floor(self)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        min1(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        max1(self, other)
    }
    #[inline(always)]
    fn clamp(self, lo: f32, hi: f32) -> Self {
        min1(hi, max1(lo, self))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn select(mask: bool, if_true: Self, if_false: Self) -> Self {
        if mask { if_true } else { if_false }
    }
}

/// [`LANES`] f32 values, one per rollout, operated on element by element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes(pub [f32; LANES]);

/// One comparison result per lane of [`Lanes`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaneMask(pub [bool; LANES]);

impl Lanes {
    /// Every lane `value`.
    #[inline(always)]
    pub fn splat(value: f32) -> Self {
        Self([value; LANES])
    }

    /// The first [`LANES`] values of `src`; when `src` is shorter (but not empty), its values
    /// followed by copies of its last one.
    ///
    /// # Panics
    /// If `src` is empty.
    #[inline(always)]
    pub fn load_padded(src: &[f32]) -> Self {
        if src.len() >= LANES {
            return Self::load(src);
        }
        let last = src.len() - 1;
        Self(std::array::from_fn(|i| src[i.min(last)]))
    }

    /// The first [`LANES`] values of `src`.
    ///
    /// # Panics
    /// If `src` is shorter.
    #[inline(always)]
    pub fn load(src: &[f32]) -> Self {
        Self(*src.first_chunk().expect("at least LANES values"))
    }

    /// Writes the lanes into the first [`LANES`] places of `dst`.
    ///
    /// # Panics
    /// If `dst` is shorter.
    #[inline(always)]
    pub fn store(self, dst: &mut [f32]) {
        *dst.first_chunk_mut().expect("at least LANES places") = self.0;
    }

    /// `f` applied to every lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f32) -> f32) -> Self {
        let mut out = self.0;
        for v in &mut out {
            *v = f(*v);
        }
        Self(out)
    }

    /// `f` applied lane by lane to `self` and `other`.
    #[inline(always)]
    pub fn zip_map(self, other: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        let mut out = self.0;
        for (v, o) in out.iter_mut().zip(other.0) {
            *v = f(*v, o);
        }
        Self(out)
    }

    #[inline(always)]
    fn compare(self, other: Self, f: impl Fn(f32, f32) -> bool) -> LaneMask {
        let mut out = [false; LANES];
        for ((m, a), b) in out.iter_mut().zip(self.0).zip(other.0) {
            *m = f(a, b);
        }
        LaneMask(out)
    }
}

impl From<f32> for Lanes {
    #[inline(always)]
    fn from(value: f32) -> Self {
        Self::splat(value)
    }
}

/// The four arithmetic operators with `Lanes` and with `f32` on the right, and their
/// assigning forms.
macro_rules! lane_ops {
    ($($op:ident $method:ident $assign:ident $assign_method:ident $sym:tt;)*) => {$(
        impl $op for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $method(self, other: Lanes) -> Lanes {
                self.zip_map(other, |a, b| a $sym b)
            }
        }
        impl $op<f32> for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $method(self, other: f32) -> Lanes {
                self.map(|a| a $sym other)
            }
        }
        impl $assign for Lanes {
            #[inline(always)]
            fn $assign_method(&mut self, other: Lanes) {
                *self = *self $sym other;
            }
        }
    )*};
}

lane_ops! {
    Add add AddAssign add_assign +;
    Sub sub SubAssign sub_assign -;
    Mul mul MulAssign mul_assign *;
    Div div DivAssign div_assign /;
}

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        self.map(|a| -a)
    }
}

impl BitAnd for LaneMask {
    type Output = LaneMask;
    #[inline(always)]
    fn bitand(self, other: LaneMask) -> LaneMask {
        LaneMask(std::array::from_fn(|i| self.0[i] & other.0[i]))
    }
}

impl BitOr for LaneMask {
    type Output = LaneMask;
    #[inline(always)]
    fn bitor(self, other: LaneMask) -> LaneMask {
        LaneMask(std::array::from_fn(|i| self.0[i] | other.0[i]))
    }
}

impl Not for LaneMask {
    type Output = LaneMask;
    #[inline(always)]
    fn not(self) -> LaneMask {
        LaneMask(self.0.map(|m| !m))
    }
}

impl Real for Lanes {
    type Mask = LaneMask;
    #[inline(always)]
    fn sin(self) -> Self {
        self.map(math::sin)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        self.map(math::cos)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (mut s, mut c) = ([0.0; LANES], [0.0; LANES]);
        for ((s, c), x) in s.iter_mut().zip(&mut c).zip(self.0) {
            (*s, *c) = math::sincos(x);
        }
        (Self(s), Self(c))
    }
    #[inline(always)]
    fn exp(self) -> Self {
        self.map(math::exp)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        self.map(math::ln)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(math::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f32::abs)
    }
    #[inline(always)]
    fn floor(self) -> Self {
        self.map(f32::floor)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        self.zip_map(other, min1)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        self.zip_map(other, max1)
    }
    #[inline(always)]
    fn clamp(self, lo: f32, hi: f32) -> Self {
        self.map(|x| min1(hi, max1(lo, x)))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> LaneMask {
        self.compare(other, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, other: Self) -> LaneMask {
        self.compare(other, |a, b| a <= b)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> LaneMask {
        self.compare(other, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, other: Self) -> LaneMask {
        self.compare(other, |a, b| a >= b)
    }
    #[inline(always)]
    fn select(mask: LaneMask, if_true: Self, if_false: Self) -> Self {
        let mut out = if_false.0;
        for ((o, m), t) in out.iter_mut().zip(mask.0).zip(if_true.0) {
            if m {
                *o = t;
            }
        }
        Self(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inputs with the cases where instruction sets could differ: signed zeros, NaN,
    /// infinities, ties, huge and tiny values.
    fn inputs() -> Vec<Lanes> {
        let special = [
            0.0,
            -0.0,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1.0,
            -1.0,
            0.5,
            -2.5,
            1e-30,
            3e38,
            -87.5,
            100.0,
            1e5,
            std::f32::consts::PI,
            -7.25,
        ];
        let mut out = vec![Lanes(special)];
        out.extend((0..64).map(|j| Lanes(std::array::from_fn(|i| ((i * 64 + j) as f32 * 0.731).sin() * 40.0))));
        out
    }

    /// An operation's name, its lane form and its `f32` form.
    type Unary = (&'static str, fn(Lanes) -> Lanes, fn(f32) -> f32);
    type Binary = (&'static str, fn(Lanes, Lanes) -> Lanes, fn(f32, f32) -> f32);

    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// Every lane of every operation equals the `f32` operation on that lane, in the build's
    /// baseline and in the widest instruction set, pairing each input with the next one. (On a
    /// concrete `f32`, `x.ln()` is libm's inherent method: the trait's is named explicitly.)
    #[test]
    fn every_lane_equals_f32() {
        let unary: [Unary; 9] = [
            ("sin", Real::sin, Real::sin),
            ("cos", Real::cos, Real::cos),
            ("sin_cos.0", |x| x.sin_cos().0, |x| Real::sin_cos(x).0),
            ("sin_cos.1", |x| x.sin_cos().1, |x| Real::sin_cos(x).1),
            ("exp", Real::exp, Real::exp),
            ("ln", |x| x.abs().ln(), |x| Real::ln(x.abs())),
            ("sqrt", |x| x.abs().sqrt(), |x| Real::sqrt(x.abs())),
            ("floor", Real::floor, Real::floor),
            ("clamp", |x| -x.clamp(-1.0, 2.0), |x| -Real::clamp(x, -1.0, 2.0)),
        ];
        let binary: [Binary; 9] = [
            ("add", |a, b| a + b * 0.5, |a, b| a + b * 0.5),
            ("sub", |a, b| a - b / 3.0, |a, b| a - b / 3.0),
            ("mul", |a, b| a * b - 1.0, |a, b| a * b - 1.0),
            ("div", |a, b| a / b + 2.0, |a, b| a / b + 2.0),
            ("min", Real::min, Real::min),
            ("max", Real::max, Real::max),
            (
                "select lt",
                |a, b| Lanes::select(a.lt(b), a, b * 2.0),
                |a, b| f32::select(a.lt(b), a, b * 2.0),
            ),
            (
                "select le|ge",
                |a, b| Lanes::select(a.le(b) & !a.ge(b) | a.gt(b), a, b),
                |a, b| f32::select(a.le(b) & !a.ge(b) | a.gt(b), a, b),
            ),
            (
                "assign",
                |mut a, b| {
                    a += b;
                    a -= b * 0.25;
                    a *= b;
                    a /= -b;
                    a
                },
                |mut a, b| {
                    a += b;
                    a -= b * 0.25;
                    a *= b;
                    a /= -b;
                    a
                },
            ),
        ];
        let xs = inputs();
        let check = |wide: Lanes, scalar: &dyn Fn(usize) -> f32, name: &str| {
            for (i, &w) in wide.0.iter().enumerate() {
                assert!(same(w, scalar(i)), "{name} lane {i}: {w} vs {}", scalar(i));
            }
        };
        for (a, b) in xs.iter().zip(xs.iter().cycle().skip(1)) {
            for (name, wide, scalar) in unary {
                check(wide(*a), &|i| scalar(a.0[i]), name);
                check(crate::vectorize!(wide(*a)), &|i| scalar(a.0[i]), name);
            }
            for (name, wide, scalar) in binary {
                check(wide(*a, *b), &|i| scalar(a.0[i], b.0[i]), name);
                check(crate::vectorize!(wide(*a, *b)), &|i| scalar(a.0[i], b.0[i]), name);
            }
        }
    }

    #[test]
    fn min_max_clamp_resolve_ties_and_nan_by_rule() {
        assert_eq!(Real::min(0.0f32, -0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(Real::max(-0.0f32, 0.0).to_bits(), 0.0f32.to_bits());
        assert_eq!(Real::min(f32::NAN, 1.0), 1.0);
        assert!(Real::min(1.0, f32::NAN).is_nan());
        assert!(Real::clamp(f32::NAN, -1.0, 1.0).is_nan());
        assert_eq!(Real::clamp(5.0f32, -1.0, 1.0), 1.0);
        assert_eq!(Real::clamp(-5.0f32, -1.0, 1.0), -1.0);
    }

    #[test]
    fn padded_loads_repeat_the_last_value_and_stores_stop_at_the_end() {
        let values: Vec<f32> = (0..20).map(|i| i as f32).collect();
        assert_eq!(Lanes::load(&values).0[15], 15.0);
        let short = Lanes::load_padded(&values[..3]);
        assert_eq!(&short.0[..4], &[0.0, 1.0, 2.0, 2.0]);
        assert_eq!(short.0[15], 2.0);
        assert_eq!(Lanes::load_padded(&values[4..]), Lanes::load(&values[4..]));
        let mut out = [0.0; 16];
        Lanes::splat(7.0).store(&mut out);
        assert_eq!(out, [7.0; 16]);
    }

    #[test]
    #[should_panic(expected = "at least LANES values")]
    fn short_load_panics() {
        Lanes::load(&[1.0; 15]);
    }
}
