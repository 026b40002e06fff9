//! The BalanceController FMU's FMI 3.0 shared library (balance-controller-fmu3, `fmi3::export!`)
//! exports exactly the functions the standard's `fmi3Functions.h` declares,
//! each a symbol `dlsym` finds, and no other.

#[test]
fn the_library_exports_every_function_of_fmi3functions_h() {
    test_support::conformance::assert_exports_the_fmi3_functions("balance_controller_fmu3");
}
