//! `fmi3::export!` over the Achilles model, called through its `extern "C"`
//! symbols (compiled into this test as into a cdylib): the isometric closed
//! form (docs/model.md Eqn 4.22) through fmi3InstantiateCoSimulation …
//! fmi3DoStep, the token of fmi3::build's description accepted and another
//! refused, and a NULL instance refused by every kind of symbol.

fmi3::export!(achilles::Achilles);

use fmi3::types::*;
use fmi3_exports::*;
use fmu_core::Model;
use std::ffi::CString;
use std::ptr;

fn vr(name: &str) -> u32 {
    achilles::Achilles::DESCRIPTION
        .by_name(name)
        .expect(name)
        .vr
}

fn token() -> CString {
    let (token, _) =
        fmi3::build::model_description(achilles::Achilles::DESCRIPTION, env!("CARGO_PKG_VERSION"))
            .unwrap();
    CString::new(token).unwrap()
}

unsafe fn co_simulation(token: &CString) -> Fmi3Instance {
    unsafe {
        fmi3InstantiateCoSimulation(
            c"abi".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            None,
            None,
        )
    }
}

#[test]
fn co_simulation_through_the_c_symbols_gives_eqn_4_22() {
    let (b, k1, k2, f0, h) = (13_500.0, 188_000.0, 90_000.0, 250.0, 0.05);
    unsafe {
        let c = co_simulation(&token());
        assert!(!c.is_null());
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, 1.0),
            Fmi3Status::Ok
        );
        assert_eq!(fmi3SetInt64(c, &vr("drive"), 1, &2, 1), Fmi3Status::Ok);
        assert_eq!(
            fmi3SetFloat64(c, &vr("muscle.activeForce"), 1, &f0, 1),
            Fmi3Status::Ok
        );
        assert_eq!(fmi3ExitInitializationMode(c), Fmi3Status::Ok);
        let mut worst: f64 = 0.0;
        for i in 0..20 {
            let (mut e, mut t, mut r, mut last) = (true, true, true, 0.0);
            let s = fmi3DoStep(c, i as f64 * h, h, false, &mut e, &mut t, &mut r, &mut last);
            assert_eq!(s, Fmi3Status::Ok);
            let mut force = f64::NAN;
            assert_eq!(
                fmi3GetFloat64(c, &vr("tendon.force"), 1, &mut force, 1),
                Fmi3Status::Ok
            );
            let time = (i + 1) as f64 * h;
            let expected = f0 * k1 / (k1 + k2) * (1.0 - (-(k1 + k2) * time / b).exp());
            worst = worst.max((force - expected).abs());
        }
        // relative to the range of the response, 0 .. f0 k1 / (k1 + k2)
        assert!(worst / (f0 * k1 / (k1 + k2)) <= 1e-9, "error {worst}");
        // the stop time given at initialization holds
        let (mut e, mut t, mut r, mut last) = (true, true, true, 0.0);
        assert_eq!(
            fmi3DoStep(c, 1.0, h, false, &mut e, &mut t, &mut r, &mut last),
            Fmi3Status::Error
        );
        fmi3FreeInstance(c);
    }
}

#[test]
fn another_token_is_refused_and_a_null_instance_by_every_kind_of_symbol() {
    unsafe {
        assert!(co_simulation(&CString::new("{another build}").unwrap()).is_null());
        let c = ptr::null_mut();
        let mut v = 0.0;
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            Fmi3Status::Error
        );
        assert_eq!(fmi3GetFloat64(c, &0, 1, &mut v, 1), Fmi3Status::Error);
        assert_eq!(fmi3GetBoolean(c, &0, 1, &mut false, 1), Fmi3Status::Error);
        assert_eq!(fmi3GetClock(c, &0, 1, &mut false), Fmi3Status::Error);
        assert_eq!(fmi3EnterConfigurationMode(c), Fmi3Status::Error);
        assert_eq!(fmi3GetFMUState(c, &mut ptr::null_mut()), Fmi3Status::Error);
        assert_eq!(fmi3SetTime(c, 0.0), Fmi3Status::Error);
        let (mut e, mut t, mut r, mut last) = (true, true, true, 0.0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.1, false, &mut e, &mut t, &mut r, &mut last),
            Fmi3Status::Error
        );
        fmi3FreeInstance(c);
    }
}

#[test]
fn a_table_without_a_description_has_a_token_that_says_why_and_matches_none() {
    // (achilles_table::TABLE lacks the Preset items build.rs adds)
    let token = fmi3::exports::token(&achilles_table::TABLE);
    assert!(token.starts_with("(none: "), "{token}");
    assert!(token.contains("unknown enumeration Preset"), "{token}");
    assert_eq!(
        fmi3::exports::token(achilles::Achilles::DESCRIPTION),
        token_text()
    );
}

fn token_text() -> String {
    token().into_string().unwrap()
}
