//! What every reader of the harness shares, and nothing of FMI, the model or gait data:
//! opening a user's file (regular files only, read up to a limit) and names for people
//! (did-you-mean, readable labels).

pub mod input_file;
pub mod names;
