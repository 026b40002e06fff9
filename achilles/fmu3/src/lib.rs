//! The Achilles FMU's FMI 3.0 shared library: the FMI 3.0 C symbols for the
//! model library's [`achilles::Achilles`] (the same model as the 2.0 library).

fmi3::export!(achilles::Achilles);
