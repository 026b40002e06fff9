//! The BalanceController FMU's shared library: the 44 C symbols of FMI 2.0 for the
//! model library's [`balance_controller::BalanceController`].

fmi2::export!(balance_controller::BalanceController);
