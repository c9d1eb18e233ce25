//! ELU and its derivative in one pass over host memory, for the CPU
//! (flex) backend, whose `exp` is scalar libm (3.8 ms for a `[6144, 128]`
//! tensor on the 2-core dev VM, a fifth of a PPO mini-batch): a Cody–Waite
//! range reduction and a degree-7 polynomial, written so the loop
//! vectorises (AVX2 + FMA where the CPU has them, checked at run time).
//! Accuracy: within 2 ulp of `f32::exp` over `[-87, 0]` (tested).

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
