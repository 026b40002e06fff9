//! The few distributions and fit statistics the estimators need, implemented here
//! so the harness keeps its minimum supported Rust version and dependency list:
//! Student's t quantile (confidence intervals), the χ² survival function
//! (Ljung–Box test), residual autocorrelation, R², AIC and BIC.
//!
//! Accuracy: `ln_gamma` (Lanczos, g = 7) to about 1e-15 relative; the regularized
//! incomplete beta and gamma functions by Lentz's continued fraction / the power
//! series to 1e-14; quantiles by bisection to 1e-12 relative.

use serde::Serialize;

/// ln Γ(x) for x > 0 (Lanczos approximation, g = 7, 9 terms).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x)Γ(1 − x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).abs().ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction of the incomplete beta function (modified Lentz).
fn beta_continued_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=500 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function I_x(a, b), a, b > 0, x ∈ [0, 1].
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_continued_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b
    }
}

/// The regularized upper incomplete gamma function Q(a, x) = Γ(a, x)/Γ(a).
pub fn upper_incomplete_gamma(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let ln_front = -x + a * x.ln() - ln_gamma(a);
    if x < a + 1.0 {
        // Power series for P(a, x).
        let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        1.0 - sum * ln_front.exp()
    } else {
        // Continued fraction for Q(a, x) (modified Lentz).
        const TINY: f64 = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / TINY;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..=1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < TINY {
                d = TINY;
            }
            c = b + an / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        ln_front.exp() * h
    }
}

/// P(T ≤ t) for Student's t distribution with `dof` degrees of freedom.
pub fn t_cdf(t: f64, dof: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The p-quantile of Student's t distribution with `dof` > 0 degrees of freedom,
/// p ∈ (0, 1); e.g. `t_quantile(0.975, 10.0)` = 2.228 (two-sided 95 %).
pub fn t_quantile(p: f64, dof: f64) -> f64 {
    if p.is_nan() || p <= 0.0 || p >= 1.0 || dof.is_nan() || dof <= 0.0 {
        return f64::NAN;
    }
    if p < 0.5 {
        return -t_quantile(1.0 - p, dof);
    }
    if p == 0.5 {
        return 0.0;
    }
    // Upper tail probability, computed directly to keep precision far out.
    let q = 1.0 - p;
    let tail = |t: f64| 0.5 * incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
    let (mut lo, mut hi) = (0.0, 1.0);
    while tail(hi) > q {
        lo = hi;
        hi *= 2.0;
        if hi > 1e300 {
            return f64::INFINITY;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tail(mid) > q {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-13 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// P(X > x) for the χ² distribution with `dof` degrees of freedom.
pub fn chi_square_survival(x: f64, dof: f64) -> f64 {
    upper_incomplete_gamma(0.5 * dof, 0.5 * x)
}

/// Sample autocorrelation of `e` at `lag` (about the mean), in [−1, 1].
pub fn autocorrelation(e: &[f64], lag: usize) -> f64 {
    let n = e.len();
    if lag >= n {
        return 0.0;
    }
    let mean = e.iter().sum::<f64>() / n as f64;
    let denominator: f64 = e.iter().map(|v| (v - mean).powi(2)).sum();
    if denominator == 0.0 {
        return 0.0;
    }
    let numerator: f64 = (0..n - lag)
        .map(|i| (e[i] - mean) * (e[i + lag] - mean))
        .sum();
    numerator / denominator
}

/// The whiteness check of a residual sequence.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Whiteness {
    /// Lag-1 autocorrelation r₁ (|r₁| ≲ 2/√n for white residuals).
    pub lag1_autocorrelation: f64,
    /// Ljung–Box statistic Q = n(n+2)·Σₖ r_k²/(n−k), k = 1…m.
    pub ljung_box_q: f64,
    /// The number of lags m.
    pub ljung_box_lags: usize,
    /// P(χ²_m > Q): small values mean the residuals are correlated.
    pub p_value: f64,
    /// p ≥ 0.05: no evidence against white residuals at the 5 % level.
    pub white: bool,
}

/// Lag-1 autocorrelation and the Ljung–Box test with m = min(20, n/4) lags
/// (χ² with m degrees of freedom).
pub fn whiteness(e: &[f64]) -> Whiteness {
    let n = e.len();
    let m = (n / 4).clamp(1, 20);
    let nf = n as f64;
    let q: f64 = (1..=m)
        .map(|k| autocorrelation(e, k).powi(2) / (nf - k as f64))
        .sum::<f64>()
        * nf
        * (nf + 2.0);
    let p_value = chi_square_survival(q, m as f64);
    Whiteness {
        lag1_autocorrelation: autocorrelation(e, 1),
        ljung_box_q: q,
        ljung_box_lags: m,
        p_value,
        white: p_value >= 0.05,
    }
}

/// Goodness-of-fit figures of a least-squares fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitStatistics {
    /// Number of residuals n.
    pub n: usize,
    /// Number of fitted parameters p.
    pub parameters: usize,
    /// Degrees of freedom n − p.
    pub dof: usize,
    /// Residual sum of squares, unit².
    pub rss: f64,
    /// Root-mean-square residual √(RSS/n), in `unit`.
    pub rmse: f64,
    /// The residuals' unit.
    pub unit: String,
    /// 1 − RSS/TSS (TSS about the mean of the fitted signal).
    pub r_squared: f64,
    /// n·ln(RSS/n) + 2k with k = p + 1 (σ counts): Gaussian errors.
    pub aic: f64,
    /// n·ln(RSS/n) + k·ln n with k = p + 1.
    pub bic: f64,
    pub whiteness: Whiteness,
}

impl FitStatistics {
    /// The statistics of residuals `e` of a fit of `p` parameters to `signal`.
    pub fn new(signal: &[f64], e: &[f64], p: usize, unit: &str) -> FitStatistics {
        let n = e.len();
        let nf = n as f64;
        let rss: f64 = e.iter().map(|v| v * v).sum();
        let mean = signal.iter().sum::<f64>() / signal.len().max(1) as f64;
        let tss: f64 = signal.iter().map(|v| (v - mean).powi(2)).sum();
        let k = (p + 1) as f64;
        // A perfect fit gives ln 0: floor RSS at a rounding-level value.
        let scale = signal.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let rss_floor = rss.max(nf * (1e-300_f64).max((scale * 1e-16).powi(2)));
        let ln_sigma2 = (rss_floor / nf).ln();
        FitStatistics {
            n,
            parameters: p,
            dof: n.saturating_sub(p),
            rss,
            rmse: (rss / nf).sqrt(),
            unit: unit.to_owned(),
            r_squared: if tss > 0.0 { 1.0 - rss / tss } else { f64::NAN },
            aic: nf * ln_sigma2 + 2.0 * k,
            bic: nf * ln_sigma2 + k * nf.ln(),
            whiteness: whiteness(e),
        }
    }
}
