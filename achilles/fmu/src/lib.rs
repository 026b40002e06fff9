//! The Achilles FMU's shared library: the 44 C symbols of FMI 2.0 for the
//! model library's [`achilles::Achilles`].

fmi2::export!(achilles::Achilles);
