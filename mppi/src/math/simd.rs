//! Runtime selection of the widest vector instructions for hot loops.

/// Runs the expression compiled for the widest vector instructions the CPU has (see
/// [`simd`](crate::math)).
#[macro_export]
macro_rules! vectorize {
    ($($body:tt)*) => {
        $crate::math::vectorized(
            #[inline(always)]
            || { $($body)* },
        )
    };
}

/// The instruction set a closure given to [`vectorized`] runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// The build's baseline (SSE2 on a default x86-64 build).
    Baseline,
    /// AVX2 with FMA, BMI1, BMI2 and POPCNT.
    Avx2,
    /// AVX-512 (F, VL, DQ, BW).
    Avx512,
}

/// The level [`vectorized`] uses: the best this CPU supports, or a lower one named by the
/// environment variable `MPPI_SIMD` (`baseline`, `avx2` or `avx512`; read once), which is how
/// the benchmarks compare instruction sets. A level the CPU lacks is never used.
#[inline]
pub fn level() -> Level {
    static LEVEL: std::sync::OnceLock<Level> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| {
        let best = detected();
        match std::env::var("MPPI_SIMD").as_deref() {
            Ok("baseline") => Level::Baseline,
            Ok("avx2") if best != Level::Baseline => Level::Avx2,
            _ => best,
        }
    })
}

/// The best level this CPU supports.
pub fn detected() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        // Every feature the level's wrapper enables (see `run_avx2` and `run_avx512`).
        let avx2 = std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("fma")
            && std::is_x86_feature_detected!("bmi1")
            && std::is_x86_feature_detected!("bmi2")
            && std::is_x86_feature_detected!("popcnt");
        if avx2
            && std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512vl")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512bw")
        {
            return Level::Avx512;
        }
        if avx2 {
            return Level::Avx2;
        }
    }
    Level::Baseline
}

/// Runs `f` compiled for the widest vector instructions the CPU has.
#[inline(always)]
pub fn vectorized<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        match level() {
            // SAFETY: the CPU supports the features these functions are compiled for.
            Level::Avx512 => return unsafe { run_avx512(f) },
            Level::Avx2 => return unsafe { run_avx2(f) },
            Level::Baseline => {}
        }
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2,fma,bmi1,bmi2,popcnt")]
unsafe fn run_avx512<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,popcnt")]
unsafe fn run_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}
