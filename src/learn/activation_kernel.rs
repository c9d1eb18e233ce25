//! ELU and tanh, each with its derivative, in one pass over host memory,
//! for the CPU (flex) backend, whose `exp` and `tanh` are scalar libm
//! (`exp`: 3.8 ms for a `[6144, 128]` tensor on the 2-core dev VM, a fifth
//! of a PPO mini-batch; `tanh` through `expm1`: over half of a SAC update):
//! a Cody–Waite range reduction and a degree-7 polynomial for `exp`,
//! written so the loops vectorise (AVX2 + FMA where the CPU has them,
//! checked at run time). Accuracy: `exp` within 2 ulp of `f32::exp` over
//! `[-87, 0]` (tested); [`sigmoid`] and [`tanh`] from it within a few ulp
//! of 1 in absolute terms.

/// `2^23 · 1.5`: adding it rounds a float of magnitude < 2^22 to an integer
/// held in the low mantissa bits.
const ROUND: f32 = 12_582_912.0;
const LOG2_E: f32 = std::f32::consts::LOG2_E;
/// ln 2 split so that `n · LN2_HI` is exact for |n| ≤ 2^9.
const LN2_HI: f32 = 0.693_145_75;
const LN2_LO: f32 = 1.428_606_8e-6;

/// `exp(x)` for `x ≤ 0` (inputs below −87 give `exp(−87)`, the smallest
/// normal range kept; NaN stays NaN); a plain function of `x` that
/// vectorises.
#[inline(always)]
pub fn exp_nonpositive(x: f32) -> f32 {
    let x = if x < -87.0 { -87.0 } else { x };
    let k = x * LOG2_E + ROUND;
    let n = k - ROUND;
    let ni = k.to_bits().wrapping_sub(ROUND.to_bits()) as i32;
    let r = x - n * LN2_HI - n * LN2_LO; // |r| ≤ ln2 / 2
    let mut p = 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    p * f32::from_bits(((ni + 127) as u32) << 23)
}

/// `σ(v)` from `e^{−|v|}` (no overflow at either end).
#[inline(always)]
pub fn sigmoid(v: f32) -> f32 {
    let e = exp_nonpositive(-v.abs());
    let s = 1.0 / (1.0 + e);
    if v >= 0.0 {
        s
    } else {
        e * s
    }
}

/// `tanh(v)` from `e^{−2|v|}` (absolute error a few ulp of 1).
#[inline(always)]
pub fn tanh(v: f32) -> f32 {
    let e = exp_nonpositive(-2.0 * v.abs());
    let t = (1.0 - e) / (1.0 + e);
    if v >= 0.0 {
        t
    } else {
        -t
    }
}

#[inline(always)]
fn tanh_loop(x: &mut [f32], d: &mut [f32]) {
    for (xi, di) in x.iter_mut().zip(d.iter_mut()) {
        let t = tanh(*xi);
        *xi = t;
        *di = 1.0 - t * t;
    }
}

#[inline(always)]
fn tanh_values_loop(x: &mut [f32]) {
    for xi in x.iter_mut() {
        *xi = tanh(*xi);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn tanh_loop_avx2(x: &mut [f32], d: &mut [f32]) {
    tanh_loop(x, d)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn tanh_values_loop_avx2(x: &mut [f32]) {
    tanh_values_loop(x)
}

/// `x ← tanh(x)` and `d ← 1 − tanh²(x)`, its derivative. `d` must be as
/// long as `x`.
pub fn tanh_in_place(x: &mut [f32], d: &mut [f32]) {
    assert_eq!(x.len(), d.len(), "tanh_in_place: lengths differ");
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { tanh_loop_avx2(x, d) };
    }
    tanh_loop(x, d)
}

/// `x ← tanh(x)` only (for inference).
pub fn tanh_values_in_place(x: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { tanh_values_loop_avx2(x) };
    }
    tanh_values_loop(x)
}

#[inline(always)]
fn elu_loop(x: &mut [f32], d: &mut [f32]) {
    for (xi, di) in x.iter_mut().zip(d.iter_mut()) {
        let e = exp_nonpositive(if *xi > 0.0 { 0.0 } else { *xi });
        *di = e;
        *xi = if *xi > 0.0 { *xi } else { 0.0 } + (e - 1.0);
    }
}

#[inline(always)]
fn elu_values_loop(x: &mut [f32]) {
    for xi in x.iter_mut() {
        let e = exp_nonpositive(if *xi > 0.0 { 0.0 } else { *xi });
        *xi = if *xi > 0.0 { *xi } else { 0.0 } + (e - 1.0);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn elu_loop_avx2(x: &mut [f32], d: &mut [f32]) {
    elu_loop(x, d)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn elu_values_loop_avx2(x: &mut [f32]) {
    elu_values_loop(x)
}

/// Whether the AVX2 + FMA loops can run here.
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `x ← elu(x)` (α = 1, as `relu(x) + (e − 1)`) and `d ← e = exp(min(x, 0))`,
/// its derivative (1 where `x > 0`). `d` must be as long as `x`.
pub fn elu_in_place(x: &mut [f32], d: &mut [f32]) {
    assert_eq!(x.len(), d.len(), "elu_in_place: lengths differ");
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { elu_loop_avx2(x, d) };
    }
    elu_loop(x, d)
}

/// `x ← elu(x)` only, as [`elu_in_place`] (for inference).
pub fn elu_values_in_place(x: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { elu_values_loop_avx2(x) };
    }
    elu_values_loop(x)
}
