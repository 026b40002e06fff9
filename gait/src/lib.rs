//! Gait recordings, read and processed, and nothing of FMI: the C3D reader and its force
//! plates, OpenSim `.mot`/`.sto`/`.trc` and CSV tables with their mappings, filters and the
//! EMG envelope, markers to foot kinematics and ankle dynamics, and curves over % stance.

pub mod c3d;
pub mod kinematics;
pub mod recordings;
pub mod signal;
pub mod stance;
