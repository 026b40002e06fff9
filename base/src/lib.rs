//! What every reader of the harness shares, and nothing of FMI, the model or gait data:
//! opening a user's file (regular files only, read up to a limit), names for people
//! (did-you-mean, readable labels) and the `name = value` lines of start-value files and
//! `--set` ([`assignments`]).

pub mod assignments;
pub mod input_file;
pub mod limits;
pub mod names;
