//! The BalanceController FMU's FMI 3.0 shared library: the FMI 3.0 C symbols
//! for the model library's [`balance_controller::BalanceController`] (the same
//! model as the 2.0 library).

fmi3::export!(balance_controller::BalanceController);
