//! Generates, from the variable table (the build-dependency `balance-controller-table`),
//! through `fmi2::build`: `$OUT_DIR/modelDescription.xml` and
//! `$OUT_DIR/fmi2_generated.rs` (the GUID, value-reference and slot constants, the
//! access table, the description).

fn main() {
    fmi2::build::model_library(&balance_controller_table::TABLE, "crate::variables::TABLE");
}
