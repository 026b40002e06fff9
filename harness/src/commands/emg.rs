//! `harness emg`: raw EMG to linear envelopes (`harness::emg`).

use clap::Args;
use harness::signal::{EmgOptions, Normalisation};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `harness emg`.
#[derive(Args)]
pub struct EmgArgs {
    /// A .c3d (or a .zip of one: its analog channels) or a recording (.sto, .mot, .csv, .tsv,
    /// .txt: its columns), uniformly sampled.
    file: PathBuf,
    /// A raw EMG channel: the C3D analog label or the column name, exact; repeatable.
    #[arg(long = "channel", value_name = "NAME", required = true)]
    channels: Vec<String>,
    /// Band-pass edges LOW,HIGH in Hz, or `off` to rectify the signal as it is.
    #[arg(long, value_name = "LOW,HIGH", default_value = "20,450")]
    band: String,
    /// Band-pass order N, as butter(N, [LOW, HIGH]): 2N poles, run forward and backward.
    #[arg(long, value_name = "N", default_value_t = harness::signal::DEFAULT_BAND_ORDER)]
    band_order: usize,
    /// Envelope low-pass cutoff, Hz (−3 dB per pass, −6 dB after both).
    #[arg(long, value_name = "HZ", default_value_t = harness::signal::DEFAULT_ENVELOPE_HZ)]
    envelope: f64,
    /// Envelope low-pass order, run forward and backward.
    #[arg(long, value_name = "N", default_value_t = harness::signal::DEFAULT_ENVELOPE_ORDER)]
    envelope_order: usize,
    /// Divide by this MVC envelope value (raw unit): once for all channels, or once per
    /// --channel in order.
    #[arg(long, value_name = "V", conflicts_with = "peak")]
    mvc: Vec<f64>,
    /// Divide each envelope by its own peak.
    #[arg(long)]
    peak: bool,
    /// Clamp the normalised envelope to 0-1, for an excitation input (the low-pass dips
    /// below 0 next to bursts; a contraction can exceed its MVC); the summary counts them.
    #[arg(long)]
    clamp: bool,
    /// The envelope CSV.
    #[arg(long, value_name = "FILE", default_value = "out/emg/envelope.csv")]
    output: PathBuf,
}

/// Writes the envelopes and prints their summary.
pub fn run(args: EmgArgs) -> Result<ExitCode, String> {
    let config = harness::emg::EmgConfig {
        input: args.file,
        channels: args.channels,
        options: EmgOptions {
            band: band(&args.band)?,
            band_order: args.band_order,
            envelope_hz: args.envelope,
            envelope_order: args.envelope_order,
            normalisation: if args.peak {
                Normalisation::Peak
            } else {
                Normalisation::None
            },
        },
        mvc: args.mvc,
        clamp: args.clamp,
        output: args.output.clone(),
    };
    let result = harness::emg::run(&config)?;
    print!("{}", harness::emg::summary_text(&result));
    println!("wrote {}", args.output.display());
    Ok(ExitCode::SUCCESS)
}

/// `--band`: the band-pass edges in Hz, or `None` for `off`.
fn band(text: &str) -> Result<Option<(f64, f64)>, String> {
    match text.trim() {
        "off" | "none" => Ok(None),
        text => {
            let parts: Vec<&str> = text.split(',').map(str::trim).collect();
            let number = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
            match parts.as_slice() {
                [low, high] => Ok(Some(
                    number(low)
                        .zip(number(high))
                        .ok_or_else(|| band_error(text))?,
                )),
                _ => Err(band_error(text)),
            }
        }
    }
}

fn band_error(text: &str) -> String {
    format!("--band {text}: expected LOW,HIGH in Hz (e.g. 20,450) or off")
}
