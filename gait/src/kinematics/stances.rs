//! One stance of one foot, foot strike to foot off, with the plates that carried it:
//! what the stance finder (`lab`), the plate-gap bridge, the bounds check and the
//! window of a foot all speak of, so it lives apart from each of them.

use super::profile::Side;

/// One stance of one foot.
#[derive(Debug, Clone, PartialEq)]
pub struct Stance {
    /// The foot.
    pub side: Side,
    /// Foot strike, s (the first frame's time when it was before the recording).
    pub strike_s: f64,
    /// The foot strike was before the recording started.
    pub strike_before_recording: bool,
    /// Foot off, s; `None` when the recording ends first.
    pub off_s: Option<f64>,
    /// The plate(s) that carried it, when measured.
    pub plates: Vec<usize>,
    /// Why it has no usable ground reaction, if it has none.
    pub skipped: Option<String>,
}

impl Stance {
    /// `right stance 1.661–2.364 s` (the name used in summaries).
    pub fn name(&self) -> String {
        match self.off_s {
            Some(off) if self.strike_before_recording => {
                format!("{} stance to {off:.3} s", self.side)
            }
            Some(off) => format!("{} stance {:.3}–{:.3} s", self.side, self.strike_s, off),
            None => format!("{} stance from {:.3} s", self.side, self.strike_s),
        }
    }
}
