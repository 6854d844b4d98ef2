//! Fast, vectorisable f32 transcendental functions with stated error bounds.

/// Adding then subtracting 1.5 * 2^23 rounds an f32 of magnitude below 2^22 to the nearest
/// integer (ties to even), and its low mantissa bits hold that integer modulo 2^22.
const ROUND_MAGIC: f32 = 12_582_912.0;

/// Rounds to the nearest integer (ties to even) for |x| < 2^22, returning the rounded value and
/// its low bits as an integer.
#[inline(always)]
fn round_with_bits(x: f32) -> (f32, i32) {
    let shifted = x + ROUND_MAGIC;
    let low_bits = (shifted.to_bits() & 0x007f_ffff) as i32 - 0x0040_0000;
    (shifted - ROUND_MAGIC, low_bits)
}

/// [`exp`] is exactly 0 for arguments below this (no denormals): a sum of exponentials may skip
/// such terms without changing its bits.
pub const EXP_ZERO_BELOW: f32 = -87.33;

/// e^x as `2^n p(r)` with `x = n ln2 + r`, `|r| <= ln2/2`: 0 for x < [`EXP_ZERO_BELOW`] (no
/// denormals), saturated at e^88.
#[inline(always)]
fn exp_with(x: f32, p: impl Fn(f32) -> f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    let clamped = x.clamp(EXP_ZERO_BELOW, 88.0);
    let (n, ni) = round_with_bits(clamped * LOG2E);
    let r = (clamped - n * LN2_HI) - n * LN2_LO;
    let scale = f32::from_bits(((ni + 127) as u32) << 23);
    let y = p(r) * scale;
    if x < EXP_ZERO_BELOW { 0.0 } else { y }
}

/// e^x. Returns 0 for x < [`EXP_ZERO_BELOW`] (no denormals) and saturates at e^88.
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    // Taylor series to degree 7 on |r| <= ln2/2: truncation below 6e-9 relative.
    exp_with(x, |r| {
        1.0 + r
            * (1.0
                + r * (0.5
                    + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0 + r * (1.0 / 5040.0)))))))
    })
}

/// [`exp`] with a degree-4 polynomial instead of degree 7: relative error below 5e-6 on
/// [-87, 88] (see the [module](crate::math) doc), the same range handling (0 below
/// [`EXP_ZERO_BELOW`], saturation at e^88) and six operations fewer.
#[inline(always)]
pub fn fast_exp(x: f32) -> f32 {
    // The Chebyshev interpolant of e^r on |r| <= ln2/2 (its middle node is 0, so p(0) = 1):
    // truncation below 3.5e-6 relative.
    exp_with(x, |r| {
        1.0 + r * (0.999_962_3 + r * (0.499_993_7 + r * (0.167_921_43 + r * 0.041_875_644)))
    })
}

/// `x = 2^e m` with `m` in [sqrt(1/2), sqrt(2)), as `(e, m)`, for a positive normal `x`.
#[inline(always)]
fn log_reduce(x: f32) -> (f32, f32) {
    let bits = x.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127;
    let mantissa = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    // Bring the mantissa into [sqrt(1/2), sqrt(2)) so that m - 1 is in [-0.293, 0.415).
    let big = mantissa > std::f32::consts::SQRT_2;
    let m = if big { mantissa * 0.5 } else { mantissa };
    ((exponent + i32::from(big)) as f32, m)
}

/// Natural logarithm of a positive normal f32. Non-positive inputs give garbage, as callers
/// pass only uniforms in (0, 1).
#[inline(always)]
pub fn ln(x: f32) -> f32 {
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    let (e, m) = log_reduce(x);
    // The series argument stays below 0.172.
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    // ln(m) = 2 atanh(s) = 2 (s + s^3/3 + ... + s^9/9); next term below 1e-9.
    let series = 2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0)))));
    e * LN2_HI + (series + e * LN2_LO)
}

/// [`ln`] with a division-free degree-6 polynomial: relative error below 2e-6 (see the
/// [module](crate::math) doc). Non-positive inputs give garbage.
#[inline(always)]
pub fn fast_ln(x: f32) -> f32 {
    let (e, m) = log_reduce(x);
    // ln(1 + f) = f p(f), p the Chebyshev interpolant of ln(1 + f) / f on m's range: relative
    // truncation below 1.3e-6, and m - 1 is exact (Sterbenz), so ln x keeps its sign near 1.
    let f = m - 1.0;
    let p = 1.000_001_1
        + f * (-0.500_008_76
            + f * (0.333_135_63 + f * (-0.249_203_37 + f * (0.205_254_44 + f * (-0.185_738_4 + f * 0.116_578_065)))));
    e * std::f32::consts::LN_2 + f * p
}

/// Sine and cosine polynomials on [-pi/4, pi/4]; truncation below 3e-10.
#[inline(always)]
fn sincos_reduced(r: f32) -> (f32, f32) {
    let r2 = r * r;
    let s = r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362_880.0)))));
    let c =
        1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40_320.0 + r2 * (-1.0 / 3_628_800.0)))));
    (s, c)
}

/// Maps the reduced (sin, cos) to the quadrant `q` (mod 4).
#[inline(always)]
fn quadrant(s: f32, c: f32, q: i32) -> (f32, f32) {
    let swap = q & 1 != 0;
    let (s1, c1) = if swap { (c, -s) } else { (s, c) };
    if q & 2 != 0 { (-s1, -c1) } else { (s1, c1) }
}

/// sin(x) and cos(x) together, for |x| up to about 1e5 (error grows slowly with |x|).
#[inline(always)]
pub fn sincos(x: f32) -> (f32, f32) {
    const TWO_OVER_PI: f32 = std::f32::consts::FRAC_2_PI;
    // pi/2 split in three parts so that q * part is exact for |q| < 2^12.
    const PIO2_A: f32 = 1.570_312_5;
    const PIO2_B: f32 = f32::from_bits(0x39fd_a000); // 4.8375130e-4
    const PIO2_C: f32 = f32::from_bits(0x33a2_2169); // 7.5497901e-8
    let (q, qi) = round_with_bits(x * TWO_OVER_PI);
    let r = ((x - q * PIO2_A) - q * PIO2_B) - q * PIO2_C;
    let (s, c) = sincos_reduced(r);
    quadrant(s, c, qi)
}

/// sin(x).
#[inline(always)]
pub fn sin(x: f32) -> f32 {
    sincos(x).0
}

/// cos(x).
#[inline(always)]
pub fn cos(x: f32) -> f32 {
    sincos(x).1
}

/// sin and cos of `2 pi turns`, reduced exactly in turns (used by the Box-Muller transform).
#[inline(always)]
pub fn sincos_turns(turns: f32) -> (f32, f32) {
    let (q, qi) = round_with_bits(turns * 4.0);
    let r = (turns - q * 0.25) * std::f32::consts::TAU;
    let (s, c) = sincos_reduced(r);
    quadrant(s, c, qi)
}

/// [`sincos_turns`] with polynomials of degrees 5 and 6 in turns: absolute error below 2e-6.
#[inline(always)]
pub fn fast_sincos_turns(turns: f32) -> (f32, f32) {
    let (q, qi) = round_with_bits(turns * 4.0);
    // |r| <= 1/8 turn; Chebyshev interpolants of sin(2 pi r) / r and (cos(2 pi r) - 1) / r^2
    // in r^2: truncation below 1.2e-6 and 1.3e-7.
    let r = turns - q * 0.25;
    let r2 = r * r;
    let s = r * (6.283_176_4 + r2 * (-41.331_3 + r2 * 79.824_684));
    let c = 1.0 + r2 * (-19.739_202 + r2 * (64.931_206 + r2 * -84.055_67));
    quadrant(s, c, qi)
}

/// `x` limited to `[lo, hi]` (for `lo <= hi`; NaN gives `lo`). Unlike `f32::clamp` it has no
/// bounds assertion, which would keep a loop from vectorising.
#[inline(always)]
pub fn clip(x: f32, lo: f32, hi: f32) -> f32 {
    x.max(lo).min(hi)
}

/// sqrt(x); IEEE correctly rounded on every target (a single instruction).
#[inline(always)]
pub fn sqrt(x: f32) -> f32 {
    x.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(lo: f32, hi: f32, n: usize) -> impl Iterator<Item = f32> {
        (0..=n).map(move |i| lo + (hi - lo) * i as f32 / n as f32)
    }

    #[test]
    fn exp_relative_error_bound() {
        let worst = grid(-87.0, 88.0, 400_000)
            .map(|x| {
                let exact = (x as f64).exp();
                ((exp(x) as f64 - exact) / exact).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 3e-7, "exp worst relative error {worst}");
    }

    #[test]
    fn exp_underflows_to_zero_and_saturates() {
        assert_eq!(exp(-88.0), 0.0);
        assert_eq!(exp(-1e30), 0.0);
        assert!(exp(1e30).is_finite());
        assert_eq!(exp(0.0), 1.0);
    }

    #[test]
    fn fast_exp_relative_error_bound() {
        let worst = |reference: fn(f32) -> f64| {
            grid(-87.0, 88.0, 400_000)
                .chain(grid(-1.0, 0.0, 100_000))
                .map(|x| ((fast_exp(x) as f64 - reference(x)) / reference(x)).abs())
                .fold(0.0, f64::max)
        };
        let against_f64 = worst(|x| (x as f64).exp());
        assert!(against_f64 < 5e-6, "fast_exp worst relative error {against_f64}");
        // Against libm's f32 exp, which rounds to within an ulp of e^x.
        let against_f32 = worst(|x| x.exp() as f64);
        assert!(against_f32 < 5e-6, "fast_exp against f32::exp {against_f32}");
    }

    #[test]
    fn fast_exp_has_the_range_of_exp() {
        for x in [-1e30, -88.0, -87.34, EXP_ZERO_BELOW, -87.0, 0.0, 88.0, 1e30] {
            assert_eq!(fast_exp(x) == 0.0, exp(x) == 0.0, "{x}");
            assert_eq!(fast_exp(x).is_finite(), exp(x).is_finite(), "{x}");
        }
        assert_eq!(fast_exp(0.0), 1.0);
    }

    #[test]
    fn ln_error_bound() {
        let worst = grid(1e-30, 1.0, 400_000)
            .chain(grid(1.0, 1e6, 400_000))
            .map(|x| {
                let exact = (x as f64).ln();
                (ln(x) as f64 - exact).abs() / exact.abs().max(1.0)
            })
            .fold(0.0, f64::max);
        assert!(worst < 2e-7, "ln worst scaled error {worst}");
        assert_eq!(ln(1.0), 0.0);
    }

    #[test]
    fn fast_ln_relative_error_bound() {
        let worst = grid(1e-30, 1.0, 400_000)
            .chain(grid(1.0, 1e6, 400_000))
            .chain(grid(0.999, 1.001, 100_000))
            .filter(|&x| x != 1.0)
            .map(|x| {
                let exact = (x as f64).ln();
                ((fast_ln(x) as f64 - exact) / exact).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 2e-6, "fast_ln worst relative error {worst}");
        assert_eq!(fast_ln(1.0), 0.0);
    }

    #[test]
    fn sin_cos_error_bound() {
        let worst = grid(-1000.0, 1000.0, 2_000_000)
            .map(|x| {
                let (s, c) = sincos(x);
                let xd = x as f64;
                (s as f64 - xd.sin()).abs().max((c as f64 - xd.cos()).abs())
            })
            .fold(0.0, f64::max);
        assert!(worst < 3e-7, "sin/cos worst absolute error {worst}");
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
    }

    #[test]
    fn sincos_turns_error_bound() {
        let worst = grid(0.0, 1.0, 1_000_000)
            .map(|t| {
                let (s, c) = sincos_turns(t);
                let a = std::f64::consts::TAU * t as f64;
                (s as f64 - a.sin()).abs().max((c as f64 - a.cos()).abs())
            })
            .fold(0.0, f64::max);
        assert!(worst < 3e-7, "sincos_turns worst absolute error {worst}");
    }

    #[test]
    fn fast_sincos_turns_error_bound() {
        let worst = grid(-1.0, 1.0, 2_000_000)
            .map(|t| {
                let (s, c) = fast_sincos_turns(t);
                let a = std::f64::consts::TAU * t as f64;
                (s as f64 - a.sin()).abs().max((c as f64 - a.cos()).abs())
            })
            .fold(0.0, f64::max);
        assert!(worst < 2e-6, "fast_sincos_turns worst absolute error {worst}");
        assert_eq!(fast_sincos_turns(0.0), (0.0, 1.0));
    }
}
