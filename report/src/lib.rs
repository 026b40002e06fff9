//! The report writers of the harness, and nothing of FMI, the model or gait data: results
//! as fmpy-compatible CSV with the names of the files written made safe ([`output`]), line
//! charts as SVG and PNG ([`plot`], the SVG text written by [`svg`]), CSV streamed row by row ([`rows`]) and the progress bars of long runs on stderr
//! ([`progress`]).

pub mod output;
pub mod plot;
pub mod progress;
pub mod rows;
pub mod svg;
