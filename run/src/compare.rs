//! A simulated signal against a reference on the same time base: RMS error, the
//! largest |error| and when it happens, Pearson's correlation, and tolerances.

use serde::Serialize;
use std::fmt;

/// How one signal (`output`) differs from another (`reference`), sample by sample.
///
/// Errors are `output − reference`, in the signal's unit. Samples where either is
/// NaN are left out and counted in `skipped`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The simulated signal, e.g. `ankle.moment`.
    pub output: String,
    /// The reference signal, e.g. `ankle_angle_r_moment_opensimID_Nm`.
    pub reference: String,
    /// The unit of both, when known (e.g. `N.m`).
    pub unit: Option<String>,
    /// Samples compared.
    pub samples: usize,
    /// Samples left out because one of the two is NaN.
    pub skipped: usize,
    /// Root-mean-square error.
    pub rms_error: f64,
    /// Mean error (bias).
    pub mean_error: f64,
    /// Largest |error|.
    pub max_abs_error: f64,
    /// Time of the largest |error|, s.
    pub time_of_max_error_s: f64,
    /// Pearson's correlation coefficient; NaN when either signal is constant.
    pub correlation: f64,
    /// Range (max − min) of the reference, to judge the errors against.
    pub reference_range: f64,
}

/// Limits on a [`Comparison`]; `None` means no limit.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tolerance {
    /// Largest acceptable RMS error.
    pub rms: Option<f64>,
    /// Largest acceptable |error| at any sample.
    pub max: Option<f64>,
}

impl Tolerance {
    /// Whether any limit is set.
    pub fn is_set(&self) -> bool {
        self.rms.is_some() || self.max.is_some()
    }
}

/// A limit of a [`Tolerance`] that a [`Comparison`] exceeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Exceedance {
    /// Which limit: `"RMS error"` or `"max |error|"`.
    pub what: &'static str,
    /// The command-line option that sets it.
    pub option: &'static str,
    /// The measured value.
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// The unit of both, when known.
    pub unit: Option<String>,
}

/// ` unit` after a number, or nothing when the unit is not known.
fn unit_suffix(unit: Option<&str>) -> String {
    unit.map(|u| format!(" {u}")).unwrap_or_default()
}

impl fmt::Display for Exceedance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let unit = unit_suffix(self.unit.as_deref());
        write!(
            f,
            "{} {:.6}{unit} exceeds {} {}{unit} by {:.6}{unit}",
            self.what,
            self.value,
            self.option,
            self.limit,
            self.value - self.limit
        )
    }
}

/// Why two signals cannot be compared.
#[derive(Debug, Clone, PartialEq)]
pub enum CompareError {
    /// The signals or the time base differ in length.
    Lengths {
        /// Samples of the time base.
        time: usize,
        /// Samples of the output.
        output: usize,
        /// Samples of the reference.
        reference: usize,
    },
    /// No sample has both values.
    NoSamples,
}

impl fmt::Display for CompareError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CompareError::Lengths {
                time,
                output,
                reference,
            } => write!(
                f,
                "cannot compare: {time} times, {output} output samples, {reference} reference samples"
            ),
            CompareError::NoSamples => {
                f.write_str("cannot compare: no sample has both an output and a reference value")
            }
        }
    }
}

impl std::error::Error for CompareError {}

/// Compares `output` with `reference`, both sampled at `time` (s).
pub fn compare(
    output_name: &str,
    reference_name: &str,
    unit: Option<&str>,
    time: &[f64],
    output: &[f64],
    reference: &[f64],
) -> Result<Comparison, CompareError> {
    if output.len() != time.len() || reference.len() != time.len() {
        return Err(CompareError::Lengths {
            time: time.len(),
            output: output.len(),
            reference: reference.len(),
        });
    }
    let pairs: Vec<(f64, f64, f64)> = time
        .iter()
        .zip(output.iter().zip(reference))
        .filter(|(_, (y, r))| !y.is_nan() && !r.is_nan())
        .map(|(&t, (&y, &r))| (t, y, r))
        .collect();
    if pairs.is_empty() {
        return Err(CompareError::NoSamples);
    }
    let n = pairs.len() as f64;
    let mut sum_sq = 0.0;
    let mut sum = 0.0;
    let (mut max_abs, mut time_of_max) = (-1.0, pairs[0].0);
    for &(t, y, r) in &pairs {
        let e = y - r;
        sum += e;
        sum_sq += e * e;
        if e.abs() > max_abs {
            max_abs = e.abs();
            time_of_max = t;
        }
    }
    let (lo, hi) = pairs.iter().fold(
        (f64::INFINITY, f64::NEG_INFINITY),
        |(lo, hi), &(_, _, r)| (lo.min(r), hi.max(r)),
    );
    Ok(Comparison {
        output: output_name.to_owned(),
        reference: reference_name.to_owned(),
        unit: unit.map(str::to_owned),
        samples: pairs.len(),
        skipped: time.len() - pairs.len(),
        rms_error: (sum_sq / n).sqrt(),
        mean_error: sum / n,
        max_abs_error: max_abs,
        time_of_max_error_s: time_of_max,
        correlation: pearson(
            &pairs.iter().map(|p| p.1).collect::<Vec<_>>(),
            &pairs.iter().map(|p| p.2).collect::<Vec<_>>(),
        ),
        reference_range: hi - lo,
    })
}

/// Pearson's correlation coefficient of two equally long series; NaN when either is
/// constant (or they are empty).
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len());
    if n == 0 {
        return f64::NAN;
    }
    let mean = |v: &[f64]| v[..n].iter().sum::<f64>() / n as f64;
    let (mx, my) = (mean(x), mean(y));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x[..n].iter().zip(&y[..n]) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if sxx == 0.0 || syy == 0.0 {
        return f64::NAN;
    }
    sxy / (sxx * syy).sqrt()
}

impl Comparison {
    /// The limits of `tolerance` this comparison exceeds (empty when within all).
    pub fn check(&self, tolerance: &Tolerance) -> Vec<Exceedance> {
        let mut exceeded = Vec::new();
        let mut test = |what, option, value: f64, limit: Option<f64>| {
            if let Some(limit) = limit {
                if value > limit || value.is_nan() {
                    exceeded.push(Exceedance {
                        what,
                        option,
                        value,
                        limit,
                        unit: self.unit.clone(),
                    });
                }
            }
        };
        test(
            "RMS error",
            "--tolerance-rms",
            self.rms_error,
            tolerance.rms,
        );
        test(
            "max |error|",
            "--tolerance-max",
            self.max_abs_error,
            tolerance.max,
        );
        exceeded
    }

    /// The comparison as pretty-printed JSON.
    pub fn to_json(&self) -> String {
        // Serializing plain numbers and strings cannot fail; NaN becomes null.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let unit = unit_suffix(self.unit.as_deref());
        writeln!(f, "{} vs {}", self.output, self.reference)?;
        write!(f, "  samples            {}", self.samples)?;
        if self.skipped > 0 {
            write!(f, " ({} left out: NaN)", self.skipped)?;
        }
        writeln!(f)?;
        writeln!(f, "  RMS error          {:.6}{unit}", self.rms_error)?;
        writeln!(
            f,
            "  max |error|        {:.6}{unit} at t = {:.4} s",
            self.max_abs_error, self.time_of_max_error_s
        )?;
        writeln!(f, "  mean error (bias)  {:.6}{unit}", self.mean_error)?;
        if self.correlation.is_nan() {
            writeln!(f, "  correlation        undefined (a constant signal)")?;
        } else {
            writeln!(f, "  correlation        {:.6}", self.correlation)?;
        }
        write!(f, "  reference range    {:.4}{unit}", self.reference_range)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_correlation_and_tolerance() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let r = [0.0, 1.0, 2.0, 3.0];
        let y = [0.0, 1.0, 2.0, 5.0];
        let c = compare("y", "r", Some("N.m"), &t, &y, &r).unwrap();
        assert_eq!(c.samples, 4);
        assert!((c.rms_error - 1.0).abs() < 1e-15); // sqrt(4 / 4)
        assert_eq!(c.max_abs_error, 2.0);
        assert_eq!(c.time_of_max_error_s, 3.0);
        assert!((c.mean_error - 0.5).abs() < 1e-15);
        // Pearson of (0,1,2,5) with (0,1,2,3): sxy = 8, sxx = 14, syy = 5.
        assert!((c.correlation - 8.0 / (14.0f64 * 5.0).sqrt()).abs() < 1e-15);
        assert!(c
            .check(&Tolerance {
                rms: Some(1.5),
                max: Some(2.5)
            })
            .is_empty());
        let over = c.check(&Tolerance {
            rms: Some(0.5),
            max: Some(1.0),
        });
        assert_eq!(over.len(), 2);
        assert!(over[0]
            .to_string()
            .contains("exceeds --tolerance-rms 0.5 N.m by 0.5"));
    }

    #[test]
    fn nan_samples_are_left_out() {
        let c = compare(
            "y",
            "r",
            None,
            &[0.0, 1.0, 2.0],
            &[1.0, f64::NAN, 3.0],
            &[1.0, 2.0, 3.0],
        )
        .unwrap();
        assert_eq!((c.samples, c.skipped), (2, 1));
        assert_eq!(c.max_abs_error, 0.0);
        assert!(compare("y", "r", None, &[0.0], &[f64::NAN], &[1.0]).is_err());
    }
}
