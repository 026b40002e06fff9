//! The few numbers a run is read for: peak plantarflexion ankle moment (N·m and
//! N·m/kg), peak tendon force (N and body weights) and peak tendon strain (%), each
//! with its time, and whether the strain reaches the 6–10 % band where tendons
//! start to fail (docs/model.md §3).

use serde::Serialize;
use std::fmt;

/// Standard gravity, m/s², used when the FMU does not say.
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// Lower edge of the tendon-strain risk band (6 %), as a fraction.
pub const STRAIN_RISK_LOW: f64 = 0.06;
/// Upper edge of the tendon-strain risk band (10 %), as a fraction.
pub const STRAIN_RISK_HIGH: f64 = 0.10;

/// Output names the summary reads.
pub const ANKLE_MOMENT: &str = "ankle.moment";
/// Output names the summary reads.
pub const TENDON_FORCE: &str = "tendon.force";
/// Output names the summary reads.
pub const TENDON_STRAIN: &str = "tendon.strain";

/// A signal's extreme value and when it happens.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// The value, in the signal's unit.
    pub value: f64,
    /// Its time, s.
    pub time: f64,
    /// Its sample index.
    pub index: usize,
}

/// The largest value of `values` (NaN skipped) with its time; `None` if all NaN.
pub fn max_peak(time: &[f64], values: &[f64]) -> Option<Peak> {
    extreme(time, values, |a, b| a > b)
}

/// The smallest value of `values` (NaN skipped) with its time; `None` if all NaN.
pub fn min_peak(time: &[f64], values: &[f64]) -> Option<Peak> {
    extreme(time, values, |a, b| a < b)
}

fn extreme(time: &[f64], values: &[f64], better: impl Fn(f64, f64) -> bool) -> Option<Peak> {
    let mut best: Option<Peak> = None;
    for (index, (&t, &v)) in time.iter().zip(values).enumerate() {
        if v.is_nan() {
            continue;
        }
        let replace = match &best {
            None => true,
            Some(b) => better(v, b.value),
        };
        if replace {
            best = Some(Peak {
                value: v,
                time: t,
                index,
            });
        }
    }
    best
}

/// Where a strain lies relative to the 6–10 % risk band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum StrainRisk {
    /// Below 6 %.
    Below,
    /// 6 % to 10 %: where tendons start to fail.
    InBand,
    /// Above 10 %.
    Above,
}

impl StrainRisk {
    /// The band a strain (fraction, not %) falls in.
    pub fn of(strain: f64) -> StrainRisk {
        if strain > STRAIN_RISK_HIGH {
            StrainRisk::Above
        } else if strain >= STRAIN_RISK_LOW {
            StrainRisk::InBand
        } else {
            StrainRisk::Below
        }
    }
}

/// The peaks of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Body mass used for N·m/kg and body weights, kg.
    pub body_mass_kg: Option<f64>,
    /// Gravity used for body weights, m/s².
    pub gravity: f64,
    /// Most negative `ankle.moment` (plantarflexion is negative), N·m; `None` when the
    /// output is missing or never negative.
    pub peak_plantarflexion_moment: Option<Peak>,
    /// Whether the run has an `ankle.moment` output at all.
    pub has_ankle_moment: bool,
    /// Largest `tendon.force`, N.
    pub peak_tendon_force: Option<Peak>,
    /// Largest `tendon.strain` (fraction).
    pub peak_tendon_strain: Option<Peak>,
    /// The body mass is the FMU's default `body.mass`: nobody gave the subject's.
    pub body_mass_default: bool,
    /// The tendon the strain comes from when it is not the subject's: the FMU's default
    /// or a preset, with its values (e.g. `the FMU's default tendon (tendon.k1 = 188 N/mm, …)`).
    pub tendon_default: Option<String>,
}

impl Summary {
    /// The summary of a run's outputs; `output(name)` gives a column sampled at `time`.
    pub fn new<'a>(
        time: &[f64],
        output: impl Fn(&str) -> Option<&'a [f64]>,
        body_mass_kg: Option<f64>,
        gravity: f64,
    ) -> Summary {
        let moment = output(ANKLE_MOMENT);
        Summary {
            body_mass_kg: body_mass_kg.filter(|m| m.is_finite() && *m > 0.0),
            gravity,
            peak_plantarflexion_moment: moment
                .and_then(|m| min_peak(time, m))
                .filter(|p| p.value < 0.0),
            has_ankle_moment: moment.is_some(),
            peak_tendon_force: output(TENDON_FORCE).and_then(|f| max_peak(time, f)),
            peak_tendon_strain: output(TENDON_STRAIN).and_then(|s| max_peak(time, s)),
            body_mass_default: false,
            tendon_default: None,
        }
    }

    /// Body weight m·g, N.
    pub fn body_weight(&self) -> Option<f64> {
        self.body_mass_kg.map(|m| m * self.gravity)
    }

    /// The peak plantarflexion moment's magnitude per kg body mass, N·m/kg.
    pub fn moment_per_kg(&self) -> Option<f64> {
        Some(-self.peak_plantarflexion_moment?.value / self.body_mass_kg?)
    }

    /// The peak tendon force in body weights.
    pub fn force_in_body_weights(&self) -> Option<f64> {
        Some(self.peak_tendon_force?.value / self.body_weight()?)
    }
}

impl Summary {
    /// ` (of the FMU's default mass)` after a per-kg figure, when it is.
    fn default_mass(&self) -> &'static str {
        if self.body_mass_default {
            " (of the FMU's default body mass)"
        } else {
            ""
        }
    }

    /// The strain line, where its tendon comes from, and the 6–10 % band: a note on the
    /// subject's tendon, a reference when the tendon is a default or a preset.
    fn fmt_strain(&self, f: &mut fmt::Formatter<'_>, p: Peak) -> fmt::Result {
        write!(
            f,
            "peak tendon strain          {:.2} % at t = {:.4} s",
            100.0 * p.value,
            p.time
        )?;
        let risk = StrainRisk::of(p.value);
        if let Some(tendon) = &self.tendon_default {
            writeln!(f, ", from {tendon}, not the subject's")?;
            if risk != StrainRisk::Below {
                writeln!(
                    f,
                    "  reference: tendons start to fail at 6-10 % strain (docs/model.md §3); this \
                     strain is of a default tendon, not a measure of the subject's: set \
                     tendon.k1 and tendon.restLength to judge it"
                )?;
            }
            return Ok(());
        }
        writeln!(f)?;
        match risk {
            StrainRisk::Below => Ok(()),
            StrainRisk::InBand => writeln!(
                f,
                "  note: this is within the 6-10 % band where tendons start to fail"
            ),
            StrainRisk::Above => writeln!(
                f,
                "  note: this is above 10 %, beyond the 6-10 % band where tendons start to \
                 fail: rupture is likely (or the tendon parameters are wrong)"
            ),
        }
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // An FMU with none of the outputs read here (not Achilles): nothing to say.
        if !self.has_ankle_moment
            && self.peak_tendon_force.is_none()
            && self.peak_tendon_strain.is_none()
        {
            return Ok(());
        }
        match (self.body_mass_kg, self.body_mass_default) {
            (Some(m), true) => writeln!(
                f,
                "body mass                   {m} kg (the FMU's default; give --body-mass) \
                 (body weight {:.1} N, g = {} m/s2)",
                m * self.gravity,
                self.gravity
            )?,
            (Some(m), false) => writeln!(
                f,
                "body mass                   {m:.2} kg (body weight {:.1} N, g = {} m/s2)",
                m * self.gravity,
                self.gravity
            )?,
            (None, _) => writeln!(
                f,
                "body mass                   unknown (give --body-mass or set body.mass)"
            )?,
        }
        match (self.peak_plantarflexion_moment, self.has_ankle_moment) {
            (Some(p), _) => {
                write!(f, "peak plantarflexion moment  {:.2} N.m", -p.value)?;
                if let Some(per_kg) = self.moment_per_kg() {
                    write!(f, " = {per_kg:.3} N.m/kg{}", self.default_mass())?;
                }
                writeln!(
                    f,
                    " at t = {:.4} s (ankle.moment = {:.2} N.m)",
                    p.time, p.value
                )?;
            }
            (None, true) => writeln!(
                f,
                "peak plantarflexion moment  none (ankle.moment is never negative)"
            )?,
            (None, false) => {}
        }
        if let Some(p) = self.peak_tendon_force {
            write!(f, "peak tendon force           {:.1} N", p.value)?;
            if let Some(bw) = self.force_in_body_weights() {
                write!(f, " = {bw:.2} BW{}", self.default_mass())?;
            }
            writeln!(f, " at t = {:.4} s", p.time)?;
        }
        if let Some(p) = self.peak_tendon_strain {
            self.fmt_strain(f, p)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_and_units() {
        let t = [0.0, 0.5, 1.0];
        let moment = [-10.0, -100.0, 5.0];
        let force = [200.0, 2000.0, 0.0];
        let strain = [0.01, 0.07, 0.0];
        let s = Summary::new(
            &t,
            |name| match name {
                ANKLE_MOMENT => Some(&moment[..]),
                TENDON_FORCE => Some(&force[..]),
                TENDON_STRAIN => Some(&strain[..]),
                _ => None,
            },
            Some(50.0),
            10.0,
        );
        let p = s.peak_plantarflexion_moment.unwrap();
        assert_eq!((p.value, p.time, p.index), (-100.0, 0.5, 1));
        assert_eq!(s.moment_per_kg(), Some(2.0));
        assert_eq!(s.force_in_body_weights(), Some(4.0));
        let text = s.to_string();
        assert!(
            text.contains("100.00 N.m = 2.000 N.m/kg at t = 0.5000 s"),
            "{text}"
        );
        assert!(text.contains("2000.0 N = 4.00 BW"), "{text}");
        assert!(
            text.contains("7.00 %") && text.contains("within the 6-10 % band"),
            "{text}"
        );
        assert_eq!(StrainRisk::of(0.12), StrainRisk::Above);
        assert_eq!(StrainRisk::of(0.05), StrainRisk::Below);
    }
}
