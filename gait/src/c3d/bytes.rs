//! The three processor formats of C3D (the fourth byte of the parameter section): byte order
//! and float encoding of every 16-bit integer and 32-bit float in the file.

/// How the file's numbers are encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    /// 84: little-endian integers, IEEE 754 floats (PC).
    Intel,
    /// 85: little-endian integers, VAX F-floating floats (DEC PDP-11/VAX).
    Dec,
    /// 86: big-endian integers and IEEE 754 floats (SGI/MIPS).
    Mips,
}

impl Processor {
    /// The processor for the parameter section's byte 4 (83 + 1, 2 or 3).
    pub fn from_code(code: u8) -> Option<Processor> {
        match code {
            84 => Some(Processor::Intel),
            85 => Some(Processor::Dec),
            86 => Some(Processor::Mips),
            _ => None,
        }
    }

    /// The code as stored in the file.
    pub fn code(self) -> u8 {
        match self {
            Processor::Intel => 84,
            Processor::Dec => 85,
            Processor::Mips => 86,
        }
    }

    /// A name for summaries: `Intel`, `DEC`, `SGI/MIPS`.
    pub fn name(self) -> &'static str {
        match self {
            Processor::Intel => "Intel",
            Processor::Dec => "DEC",
            Processor::Mips => "SGI/MIPS",
        }
    }

    /// A 16-bit unsigned integer.
    pub fn u16(self, b: [u8; 2]) -> u16 {
        match self {
            Processor::Intel | Processor::Dec => u16::from_le_bytes(b),
            Processor::Mips => u16::from_be_bytes(b),
        }
    }

    /// A 16-bit signed integer.
    pub fn i16(self, b: [u8; 2]) -> i16 {
        self.u16(b) as i16
    }

    /// A 32-bit float, widened to f64 exactly. DEC floats that are reserved operands (sign set,
    /// exponent zero) come back as NaN.
    pub fn f32(self, b: [u8; 4]) -> f64 {
        match self {
            Processor::Intel => f64::from(f32::from_le_bytes(b)),
            Processor::Mips => f64::from(f32::from_be_bytes(b)),
            Processor::Dec => vax_f(b),
        }
    }
}

/// A VAX F-floating number: two little-endian 16-bit words, the first holding the sign, the
/// 8-bit exponent (bias 128) and the top 7 fraction bits, the second the low 16 fraction bits;
/// value = (0.5 + f / 2^24) * 2^(e - 128), i.e. (1 + f / 2^23) * 2^(e - 129). Zero exponent:
/// 0 when the sign is clear, a reserved operand (NaN here) when it is set. Computed in f64,
/// so small exponents (e <= 2) that would be IEEE single subnormals are still exact.
pub fn vax_f(b: [u8; 4]) -> f64 {
    let high = u32::from(u16::from_le_bytes([b[0], b[1]]));
    let low = u32::from(u16::from_le_bytes([b[2], b[3]]));
    let bits = (high << 16) | low;
    let sign = bits >> 31;
    let exponent = ((bits >> 23) & 0xff) as i32;
    let fraction = bits & 0x7f_ffff;
    if exponent == 0 {
        return if sign == 0 { 0.0 } else { f64::NAN };
    }
    let magnitude = (1.0 + f64::from(fraction) / f64::from(1u32 << 23)) * 2f64.powi(exponent - 129);
    if sign == 1 {
        -magnitude
    } else {
        magnitude
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// VAX F bit patterns from the VAX architecture handbook's examples: 1.0 is 0x4080_0000
    /// as a longword (stored words swapped: 80 40 00 00), 0.5 is 0x4000_0000, -2.5 is
    /// 0xC120_0000, 0.1 is 0x3ECC_CCCD.
    #[test]
    fn vax_f_known_values() {
        let stored = |bits: u32| {
            let high = ((bits >> 16) as u16).to_le_bytes();
            let low = (bits as u16).to_le_bytes();
            [high[0], high[1], low[0], low[1]]
        };
        assert_eq!(vax_f(stored(0x4080_0000)), 1.0);
        assert_eq!(vax_f(stored(0x4000_0000)), 0.5);
        assert_eq!(vax_f(stored(0xC120_0000)), -2.5);
        assert!((vax_f(stored(0x3ECC_CCCD)) - 0.1).abs() < 1e-8);
        assert_eq!(vax_f([0, 0, 0, 0]), 0.0);
        assert!(vax_f(stored(0x8000_0000)).is_nan());
        // the same bits read as IEEE are four times the VAX value
        let ieee = f32::from_bits(0x4080_0000);
        assert_eq!(f64::from(ieee) / 4.0, vax_f(stored(0x4080_0000)));
    }

    #[test]
    fn byte_orders() {
        assert_eq!(Processor::Intel.i16([0xfe, 0xff]), -2);
        assert_eq!(Processor::Dec.i16([0xfe, 0xff]), -2);
        assert_eq!(Processor::Mips.i16([0xff, 0xfe]), -2);
        assert_eq!(Processor::Mips.f32(1.5f32.to_be_bytes()), 1.5);
        assert_eq!(Processor::Intel.f32(1.5f32.to_le_bytes()), 1.5);
    }
}
