//! `fmi_importer` against real binaries: the Achilles FMU (as a directory and as a
//! `.fmu` zip written here) checked against the closed form of passive creep, the
//! independent C fixture `harness/tests/fixtures/dahlquist` (compiled here with `cc`) checked against
//! exp(-k t), the refusals of broken FMUs, the logger, and parallel instances.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::{achilles_dir, achilles_dir_with};
use fmi_importer::{ErrorStatus, FmiStatus, Fmu, ImportError, Instance, Status, VarType};
use tempfile::TempDir;

// ---- laying out FMUs --------------------------------------------------------------

/// Zips the tree under `dir` into `zip_path`, paths relative to `dir`.
fn zip_dir(dir: &Path, zip_path: &Path) {
    fn add(zip: &mut zip::ZipWriter<fs::File>, root: &Path, dir: &Path) {
        let mut entries: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for path in entries {
            let name = path
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .into_owned();
            if path.is_dir() {
                zip.add_directory(name, zip::write::SimpleFileOptions::default())
                    .unwrap();
                add(zip, root, &path);
            } else {
                zip.start_file(name, zip::write::SimpleFileOptions::default())
                    .unwrap();
                zip.write_all(&fs::read(&path).unwrap()).unwrap();
            }
        }
    }
    let mut zip = zip::ZipWriter::new(fs::File::create(zip_path).unwrap());
    add(&mut zip, dir, dir);
    zip.finish().unwrap();
}

/// The GUID in Achilles' modelDescription.xml.
fn achilles_guid() -> String {
    model_description::ModelDescription::from_xml(achilles::MODEL_DESCRIPTION_XML)
        .unwrap()
        .guid
}

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/tests/fixtures/dahlquist")
}

/// The Dahlquist fixture compiled with `cc -shared -fPIC` (plus `flags`) and laid out as
/// an unzipped FMU in a fresh directory.
fn dahlquist_with(flags: &[&str]) -> TempDir {
    let dir = TempDir::new().expect("temp dir");
    let binaries = dir.path().join("binaries").join("linux64");
    fs::create_dir_all(&binaries).unwrap();
    fs::copy(
        fixture_dir().join("modelDescription.xml"),
        dir.path().join("modelDescription.xml"),
    )
    .unwrap();
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let output = Command::new(&compiler)
        .args(["-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra"])
        .args(flags)
        .arg("-o")
        .arg(binaries.join("dahlquist.so"))
        .arg(fixture_dir().join("dahlquist.c"))
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(
        output.status.success(),
        "{compiler} failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    dir
}

fn dahlquist() -> TempDir {
    dahlquist_with(&[])
}

fn open_err(path: &Path) -> String {
    match Fmu::open(path) {
        Ok(fmu) => panic!("{} opened: {fmu:?}", path.display()),
        Err(e) => e.to_string(),
    }
}

fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.value_reference(name).unwrap().0
}

// ---- 1. Achilles: passive creep against the closed form ---------------------------

/// Passive creep under a 1 N step of tendon force: the worst relative error of
/// `mtu.displacement` against x1(t) = (k1 + k2 − k1·exp(−k2·t/b))/(k1·k2) over 0.5 s.
fn creep_error(fmu: &Fmu) -> f64 {
    let (drive, drive_type) = fmu.value_reference("drive").unwrap();
    assert_eq!(drive_type, VarType::Enumeration);
    let (force, force_type) = fmu.value_reference("tendon.forceIn").unwrap();
    assert_eq!(force_type, VarType::Real);
    let active = vr(fmu, "muscle.activeForce");
    let x1 = vr(fmu, "mtu.displacement");
    let params = [
        vr(fmu, "muscle.b"),
        vr(fmu, "muscle.k2"),
        vr(fmu, "tendon.k1"),
    ];

    let mut instance = fmu.instantiate("creep", false).unwrap();
    assert_eq!(
        instance.setup_experiment(None, 0.0, Some(0.5)),
        Ok(Status::Ok)
    );
    instance.enter_initialization_mode().unwrap();
    instance.set_integer(&[drive], &[1]).unwrap();
    instance.set_real(&[force, active], &[1.0, 0.0]).unwrap();
    instance.exit_initialization_mode().unwrap();

    let mut drive_now = [0];
    instance.get_integer(&[drive], &mut drive_now).unwrap();
    assert_eq!(drive_now, [1]);
    let mut p = [0.0; 3];
    instance.get_real(&params, &mut p).unwrap();
    let [b, k2, k1] = p;
    assert!(b > 0.0 && k2 > 0.0 && k1 > 0.0, "parameters {p:?}");
    let exact = |t: f64| (k1 + k2 - k1 * (-k2 * t / b).exp()) / (k1 * k2);

    let h = 1e-3;
    let mut x = [0.0];
    instance.get_real(&[x1], &mut x).unwrap();
    let mut worst = ((x[0] - exact(0.0)) / exact(0.0)).abs();
    for i in 0..500 {
        let t = f64::from(i) * h;
        assert_eq!(instance.do_step(t, h), Ok(Status::Ok), "step at t = {t}");
        instance.get_real(&[x1], &mut x).unwrap();
        let expected = exact(f64::from(i + 1) * h);
        worst = worst.max(((x[0] - expected) / expected).abs());
    }
    let end = instance.get_real_status_last_successful_time().unwrap();
    assert!((end - 0.5).abs() < 1e-12, "last successful time {end}");
    // Sanity of the comparison itself: after 0.5 s (over three time constants b/k2) the
    // muscle has crept most of its way to F/k2 beyond the tendon's instant stretch F/k1.
    assert!(0.5 > 3.0 * b / k2, "b/k2 = {} s", b / k2);
    assert!(exact(0.5) - 1.0 / k1 > 0.9 / k2, "x1(0.5) = {}", exact(0.5));
    assert_eq!(instance.terminate(), Ok(Status::Ok));
    worst
}

#[test]
fn achilles_directory_matches_passive_creep() {
    let dir = achilles_dir();
    let fmu = Fmu::open(dir.path()).unwrap();
    assert_eq!(fmu.description().model_name, "Achilles");
    let error = creep_error(&fmu);
    eprintln!("passive creep: max relative error {error:e}");
    assert!(error <= 1e-9, "max relative error {error:e}");
}

/// Whether `/proc/self/mountinfo` (read here, not through the importer's `statfs`) says
/// `/dev/shm` is a tmpfs mounted without `noexec` or `ro`; the last mount there wins.
fn dev_shm_runs_binaries() -> bool {
    let info = fs::read_to_string("/proc/self/mountinfo").unwrap();
    info.lines()
        .filter_map(|line| {
            let (mount, source) = line.split_once(" - ")?;
            let fields: Vec<&str> = mount.split(' ').collect();
            (fields.get(4) == Some(&"/dev/shm")).then(|| {
                source.starts_with("tmpfs ")
                    && !fields[5].split(',').any(|o| o == "noexec" || o == "ro")
            })
        })
        .next_back()
        .unwrap_or(false)
}

#[test]
fn achilles_fmu_zip_matches_passive_creep() {
    let dir = achilles_dir();
    let zip_home = TempDir::new().unwrap();
    let zip_path = zip_home.path().join("Achilles.fmu");
    zip_dir(dir.path(), &zip_path);
    drop(dir);

    let fmu = Fmu::open(&zip_path).unwrap();
    // Unzipped elsewhere, and the resources folder passed as a file URI.
    assert!(!fmu.directory().starts_with(zip_home.path()));
    // Without TMPDIR, into a tmpfs that runs binaries: removing folders there waits for no disk.
    let tmpdir_set = std::env::var_os("TMPDIR").is_some_and(|t| !t.is_empty());
    let root = if !tmpdir_set && dev_shm_runs_binaries() {
        Path::new("/dev/shm").canonicalize().unwrap()
    } else {
        std::env::temp_dir().canonicalize().unwrap()
    };
    assert!(
        fmu.directory().starts_with(&root),
        "{} is not under {}",
        fmu.directory().display(),
        root.display()
    );
    assert!(fmu
        .directory()
        .join("binaries/linux64/Achilles.so")
        .is_file());
    let uri = fmu.resource_uri();
    assert!(
        uri.starts_with("file:///") && uri.ends_with("/resources"),
        "{uri}"
    );
    let error = creep_error(&fmu);
    eprintln!("passive creep: max relative error {error:e}");
    assert!(error <= 1e-9, "max relative error {error:e}");

    // The FMU accepted the resource URI without complaint.
    let instance = fmu.instantiate("uri", true).unwrap();
    let messages = instance.messages();
    assert!(
        messages
            .iter()
            .all(|m| !m.message.contains("resource") || !m.message.contains("continuing without")),
        "{messages:?}"
    );
    let unzipped = fmu.directory().to_path_buf();
    drop(instance);
    drop(fmu);
    assert!(
        !unzipped.exists(),
        "the unzipped copy is removed with the Fmu"
    );
}

#[test]
fn achilles_fmu_state_round_trips() {
    let dir = achilles_dir();
    let fmu = Fmu::open(dir.path()).unwrap();
    let (force, x1) = (vr(&fmu, "tendon.forceIn"), vr(&fmu, "mtu.displacement"));
    let mut a = fmu.instantiate("state", false).unwrap();
    a.setup_experiment(None, 0.0, None).unwrap();
    a.enter_initialization_mode().unwrap();
    a.set_real(&[force], &[2.0]).unwrap();
    a.exit_initialization_mode().unwrap();
    let h = 1e-3;
    let run = |instance: &mut Instance, from: u32| -> Vec<f64> {
        (from..from + 50)
            .map(|i| {
                instance.do_step(f64::from(i) * h, h).unwrap();
                let mut x = [0.0];
                instance.get_real(&[x1], &mut x).unwrap();
                x[0]
            })
            .collect()
    };
    run(&mut a, 0);
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize_fmu_state(&state).unwrap();
    assert!(!bytes.is_empty());
    let first = run(&mut a, 50);
    a.set_fmu_state(&state).unwrap();
    assert_eq!(run(&mut a, 50), first, "after fmi2SetFMUstate");
    let restored = a.deserialize_fmu_state(&bytes).unwrap();
    a.set_fmu_state(&restored).unwrap();
    assert_eq!(run(&mut a, 50), first, "after fmi2DeSerializeFMUstate");
    assert_eq!(a.free_fmu_state(restored), Ok(Status::Ok));

    // A state is only accepted by the instance that made it.
    let mut b = fmu.instantiate("other", false).unwrap();
    let err = b.set_fmu_state(&state).unwrap_err();
    assert_eq!(err.status, ErrorStatus::NotCalled);
    assert!(
        err.to_string().contains("fmi2SetFMUstate not called"),
        "{err}"
    );
    // `state` is still outstanding: dropping `a` frees it before fmi2FreeInstance.
}

// ---- 2. an FMU not built from the Achilles code --------------------------------------

/// `(t, x)` after each of `n` steps of size `h` of the fixture with rate `k`.
fn dahlquist_run(fmu: &Fmu, k: f64, h: f64, n: u32, exact: bool) -> Vec<(f64, f64)> {
    let (x, k_vr) = (vr(fmu, "x"), vr(fmu, "k"));
    let (exact_vr, exact_type) = fmu.value_reference("exact").unwrap();
    assert_eq!(exact_type, VarType::Boolean);
    let (steps, steps_type) = fmu.value_reference("steps").unwrap();
    assert_eq!(steps_type, VarType::Integer);

    let mut instance = fmu.instantiate("dahlquist", false).unwrap();
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.set_real(&[k_vr], &[k]).unwrap();
    instance.set_boolean(&[exact_vr], &[exact]).unwrap();
    instance.exit_initialization_mode().unwrap();
    let mut flag = [!exact];
    instance.get_boolean(&[exact_vr], &mut flag).unwrap();
    assert_eq!(flag, [exact]);

    let mut out = Vec::new();
    for i in 0..n {
        assert_eq!(instance.do_step(f64::from(i) * h, h), Ok(Status::Ok));
        let mut value = [0.0];
        instance.get_real(&[x], &mut value).unwrap();
        out.push((f64::from(i + 1) * h, value[0]));
    }
    let mut count = [0];
    instance.get_integer(&[steps], &mut count).unwrap();
    assert_eq!(count, [n as i32]);
    out
}

#[test]
fn dahlquist_explicit_euler_is_first_order_accurate() {
    let dir = dahlquist();
    let fmu = Fmu::open(dir.path()).unwrap();
    assert_eq!(fmu.description().model_name, "Dahlquist");
    let k = 2.0;
    let error_at_1s = |h: f64, n: u32| {
        let run = dahlquist_run(&fmu, k, h, n, false);
        for (i, &(t, x)) in run.iter().enumerate() {
            // Exactly the Euler recursion x_n = (1 - k h)^n ...
            let euler = (1.0 - k * h).powi(i as i32 + 1);
            assert!(
                ((x - euler) / euler).abs() < 1e-13,
                "t = {t}: {x} vs {euler}"
            );
            // ... within its global error bound k²·h·t/2·exp(-k t) (+ higher order).
            let exact = (-k * t).exp();
            assert!(
                x < exact && exact - x <= k * k * h * t * exact,
                "t = {t}: {x} vs {exact}"
            );
        }
        let &(t, x) = run.last().unwrap();
        assert!((t - 1.0).abs() < 1e-12);
        (-k * t).exp() - x
    };
    let coarse = error_at_1s(0.01, 100);
    let fine = error_at_1s(0.005, 200);
    let ratio = coarse / fine;
    assert!(
        (ratio - 2.0).abs() < 0.05,
        "halving h divides the error by {ratio}"
    );
}

#[test]
fn dahlquist_exact_steps_follow_the_exponential() {
    let dir = dahlquist();
    let fmu = Fmu::open(dir.path()).unwrap();
    let k = 3.0;
    for (t, x) in dahlquist_run(&fmu, k, 0.05, 40, true) {
        let exact = (-k * t).exp();
        assert!(
            ((x - exact) / exact).abs() < 1e-13,
            "t = {t}: {x} vs {exact}"
        );
    }
}

#[test]
fn dahlquist_discard_state_and_strings() {
    let dir = dahlquist();
    let fmu = Fmu::open(dir.path()).unwrap();
    let (x, label) = (vr(&fmu, "x"), vr(&fmu, "label"));
    let mut instance = fmu.instantiate("discard", false).unwrap();
    assert_eq!(instance.get_string(&[label]).unwrap(), ["dahlquist"]);
    instance.set_string(&[label], &["renamed"]).unwrap();
    assert_eq!(instance.get_string(&[label]).unwrap(), ["renamed"]);
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();

    // k h = 2.5 > 2: the fixture refuses the unstable step with fmi2Discard.
    let err = instance.do_step(0.0, 2.5).unwrap_err();
    assert_eq!(err.status, ErrorStatus::Discard);
    assert!(
        err.to_string()
            .starts_with("fmi2DoStep returned fmi2Discard: "),
        "{err}"
    );
    assert!(
        err.messages.iter().any(|m| m.contains("k*h = 2.5 > 2")),
        "{err}"
    );

    // Its FMU states work through the importer too.
    instance.do_step(0.0, 0.5).unwrap();
    let state = instance.get_fmu_state().unwrap();
    let bytes = instance.serialize_fmu_state(&state).unwrap();
    instance.do_step(0.5, 0.5).unwrap();
    let mut value = [0.0];
    instance.get_real(&[x], &mut value).unwrap();
    assert_eq!(value, [0.25]);
    instance.set_fmu_state(&state).unwrap();
    instance.get_real(&[x], &mut value).unwrap();
    assert_eq!(value, [0.5]);
    assert!(instance.deserialize_fmu_state(&bytes[1..]).is_err());
    let copy = instance.deserialize_fmu_state(&bytes).unwrap();
    instance.free_fmu_state(state).unwrap();
    instance.set_fmu_state(&copy).unwrap();
    assert_eq!(instance.get_real_status_last_successful_time(), Ok(0.5));
}

// ---- 3. refusals ---------------------------------------------------------------------

#[test]
fn refuses_what_is_not_an_fmu() {
    let tmp = TempDir::new().unwrap();

    let missing = tmp.path().join("nothing.fmu");
    let message = open_err(&missing);
    assert!(
        message.contains("nothing.fmu") && message.contains("cannot open"),
        "{message}"
    );

    let text = tmp.path().join("text.fmu");
    fs::write(&text, "this is not a zip file").unwrap();
    let message = open_err(&text);
    assert!(
        message.contains("text.fmu") && message.contains("not a zip"),
        "{message}"
    );

    // A zip cut in half is corrupt.
    let whole = achilles_dir();
    let zip_path = tmp.path().join("whole.fmu");
    zip_dir(whole.path(), &zip_path);
    let bytes = fs::read(&zip_path).unwrap();
    let cut = tmp.path().join("cut.fmu");
    fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let message = open_err(&cut);
    assert!(
        message.contains("cut.fmu") && message.contains("not a zip"),
        "{message}"
    );

    let bare = TempDir::new().unwrap();
    fs::write(bare.path().join("README.txt"), "no model description here").unwrap();
    let no_xml = tmp.path().join("no_xml.fmu");
    zip_dir(bare.path(), &no_xml);
    let message = open_err(&no_xml);
    assert!(
        message.contains("no_xml.fmu") && message.contains("no modelDescription.xml"),
        "{message}"
    );
    // The same as a directory.
    let message = open_err(bare.path());
    assert!(message.contains("no modelDescription.xml"), "{message}");
}

#[test]
fn refuses_other_fmi_versions_and_neither_interface() {
    let v1 = achilles_dir_with(|xml| xml.replacen(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#, 1));
    let message = open_err(v1.path());
    assert!(
        message.contains("modelDescription.xml")
            && message.contains(r#"fmiVersion="1.0""#)
            && message.contains("FMI 2.0 and 3.0 only"),
        "{message}"
    );

    // Model Exchange only opens (harness run integrates it); neither interface is refused.
    // (both elements are empty, `<… />`, in Achilles' description)
    let without = |xml: &str, element: &str| {
        let start = xml.find(element).expect(element);
        let end = start + xml[start..].find("/>").expect("end of the element") + 2;
        format!("{}{}", &xml[..start], &xml[end..])
    };
    let me = achilles_dir_with(|xml| without(xml, "<CoSimulation "));
    let opened = Fmu::open(me.path()).expect("an FMU with <ModelExchange> only opens");
    assert!(opened.model_exchange_functions().is_some());
    let neither = achilles_dir_with(|xml| {
        let xml = without(xml, "<CoSimulation ");
        without(&xml, "<ModelExchange ")
    });
    let message = open_err(neither.path());
    assert!(
        message.contains("modelDescription.xml")
            && (message.contains("neither <ModelExchange> nor <CoSimulation>")
                || message.contains("no <CoSimulation> and no <ModelExchange>")),
        "{message}"
    );

    let broken = achilles_dir_with(|xml| xml.replacen("</ModelVariables>", "", 1));
    let message = open_err(broken.path());
    assert!(message.contains("modelDescription.xml"), "{message}");
}

#[test]
fn refuses_a_missing_binary() {
    let dir = achilles_dir();
    fs::remove_file(dir.path().join("binaries/linux64/Achilles.so")).unwrap();
    fs::write(dir.path().join("binaries/linux64/Other.so"), "").unwrap();
    let message = open_err(dir.path());
    assert!(
        message.contains("missing binary") && message.contains("binaries/linux64/Achilles.so"),
        "{message}"
    );
    assert!(
        message.contains("Other.so"),
        "lists what is there: {message}"
    );
}

#[test]
fn refuses_a_binary_lacking_an_fmi2_function() {
    let dir = dahlquist_with(&["-DDAHLQUIST_OMIT_GET_STRING_STATUS"]);
    let message = open_err(dir.path());
    assert!(
        message.contains("dahlquist.so") && message.contains("does not export fmi2GetStringStatus"),
        "{message}"
    );
    assert!(!message.contains("fmi2GetBooleanStatus"), "{message}");

    let dir = dahlquist();
    fs::write(dir.path().join("binaries/linux64/dahlquist.so"), "not ELF").unwrap();
    let message = open_err(dir.path());
    assert!(
        message.contains("binaries/linux64/dahlquist.so: not an ELF shared library"),
        "{message}"
    );
}

#[test]
fn a_wrong_guid_fails_instantiate_with_the_fmus_message() {
    let guid = achilles_guid();
    let dir = achilles_dir_with(|xml| xml.replacen(guid.as_str(), "{wrong-guid}", 1));
    let fmu = Fmu::open(dir.path()).unwrap();
    let err = fmu.instantiate("guid", false).unwrap_err();
    let message = err.to_string();
    assert!(matches!(err, ImportError::Instantiate { .. }), "{err:?}");
    assert!(
        message.starts_with("fmi2Instantiate(\"guid\") returned NULL: "),
        "{message}"
    );
    assert!(
        message.contains("GUID {wrong-guid} does not match this binary's"),
        "{message}"
    );

    // The fixture's own wording.
    let dir = dahlquist();
    let xml = dir.path().join("modelDescription.xml");
    let text = fs::read_to_string(&xml).unwrap();
    fs::write(&xml, text.replacen("{5d3c1a9e", "{00000000", 1)).unwrap();
    let message = Fmu::open(dir.path())
        .unwrap()
        .instantiate("g", false)
        .unwrap_err()
        .to_string();
    assert!(message.contains("wrong GUID \"{00000000"), "{message}");
}

#[test]
fn argument_errors_are_caught_before_the_call() {
    let dir = achilles_dir();
    let fmu = Fmu::open(dir.path()).unwrap();
    let err = fmu.value_reference("mtu.displacment").unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains("\"mtu.displacment\"") && message.contains("mtu.displacement"),
        "{message}"
    );
    assert!(matches!(err, ImportError::UnknownVariable { .. }));

    let mut instance = fmu.instantiate("args", false).unwrap();
    let err = instance.set_real(&[20, 22], &[1.0]).unwrap_err();
    assert_eq!(err.status, ErrorStatus::NotCalled);
    assert_eq!(
        err.to_string(),
        "fmi2SetReal not called: 2 value references but 1 values"
    );
    let err = instance.get_integer(&[1], &mut [0, 0]).unwrap_err();
    assert_eq!(err.function, "fmi2GetInteger");
    let err = instance
        .set_real_input_derivatives(&[20], &[1, 1], &[0.0])
        .unwrap_err();
    assert_eq!(err.status, ErrorStatus::NotCalled);
    assert!(instance.messages().is_empty(), "nothing reached the FMU");
}

// ---- 4. the logger -------------------------------------------------------------------

#[test]
fn percent_signs_and_long_messages_arrive_intact() {
    // Achilles logs with "%s": a GUID full of conversions must come back verbatim.
    let guid = achilles_guid();
    let dir = achilles_dir_with(|xml| xml.replacen(guid.as_str(), "{100%-%s-%d-%n-%%}", 1));
    let fmu = Fmu::open(dir.path()).unwrap();
    let message = fmu.instantiate("percent", false).unwrap_err().to_string();
    assert!(
        message.contains("GUID {100%-%s-%d-%n-%%} does not match"),
        "{message}"
    );

    // The fixture logs with its own formats (%s, %lu, %%, %g, %.17g), formatted by the
    // importer's C shim; the label is far longer than the shim's stack buffer.
    let dir = dahlquist();
    let fmu = Fmu::open(dir.path()).unwrap();
    let mut instance = fmu.instantiate("long", true).unwrap();
    let label: String = (0..1000).map(|i| format!("{}%d ", i % 10)).collect();
    assert_eq!(label.len(), 4000);
    instance.take_messages();
    instance
        .set_string(&[vr(&fmu, "label")], &[&label])
        .unwrap();
    let messages = instance.take_messages();
    assert_eq!(messages.len(), 1, "{messages:?}");
    assert_eq!(
        messages[0].message,
        format!("fmi2SetString: label = \"{label}\" (4000 characters, 100% kept)")
    );
    assert_eq!(messages[0].status, FmiStatus::Ok);
    assert_eq!(messages[0].category, "logAll");
    assert_eq!(messages[0].instance_name, "long");
    assert!(instance.messages().is_empty());

    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    instance.do_step(0.0, 0.25).unwrap();
    let messages = instance.messages();
    assert_eq!(
        messages.last().map(|m| m.message.as_str()),
        Some("step 1: t = 0.25, x = 0.75 (100% explicit Euler)")
    );
}

#[test]
fn messages_of_a_failing_call_are_attached_to_its_error() {
    let dir = achilles_dir();
    let fmu = Fmu::open(dir.path()).unwrap();
    let mut instance = fmu.instantiate("early", false).unwrap();
    let err = instance.do_step(0.0, 1e-3).unwrap_err();
    assert_eq!(err.function, "fmi2DoStep");
    assert_eq!(err.status, ErrorStatus::Error);
    assert!(
        err.messages
            .iter()
            .any(|m| m.contains("illegal call sequence")),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(
        text.starts_with("fmi2DoStep returned fmi2Error: "),
        "{text}"
    );
    assert!(text.contains("illegal call sequence"), "{text}");
    // The same message is in the instance's log, with its status and category.
    let logged = instance.messages();
    assert!(
        logged.iter().any(|m| m.status == FmiStatus::Error
            && m.category == "logStatusError"
            && m.instance_name == "early"
            && m.message.contains("illegal call sequence")),
        "{logged:?}"
    );
    // A later failure carries only its own messages.
    let err = instance.enter_initialization_mode().unwrap_err();
    assert_eq!(err.function, "fmi2EnterInitializationMode");
    assert_eq!(err.messages.len(), 1, "{err:?}");
    assert!(!err.messages[0].contains("fmi2DoStep"), "{err:?}");
    // fmi2Reset leaves the Error state.
    assert_eq!(instance.reset(), Ok(Status::Ok));
    instance.setup_experiment(None, 0.0, None).unwrap();
}

// ---- 5. parallel instances -----------------------------------------------------------

/// `mtu.displacement` over 300 steps of 1 ms under `force` newtons.
fn achilles_trajectory(mut instance: Instance<'_>, fmu: &Fmu, force: f64) -> Vec<f64> {
    let (force_vr, x1) = (vr(fmu, "tendon.forceIn"), vr(fmu, "mtu.displacement"));
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.set_real(&[force_vr], &[force]).unwrap();
    instance.exit_initialization_mode().unwrap();
    (0..300)
        .map(|i| {
            let t = f64::from(i) * 1e-3;
            // A varying load, so that the two runs differ.
            instance
                .set_real(&[force_vr], &[force * (1.0 + (10.0 * t).sin())])
                .unwrap();
            instance.do_step(t, 1e-3).unwrap();
            let mut x = [0.0];
            instance.get_real(&[x1], &mut x).unwrap();
            x[0]
        })
        .collect()
}

#[test]
fn instances_in_parallel_threads_match_sequential_runs() {
    fn assert_send<T: Send>(_: &T) {}
    let dir = achilles_dir();
    let fmu = Fmu::open(dir.path()).unwrap();
    let sequential: Vec<Vec<f64>> = [1.0, 3.0]
        .iter()
        .map(|&f| achilles_trajectory(fmu.instantiate("seq", false).unwrap(), &fmu, f))
        .collect();
    assert_ne!(sequential[0], sequential[1]);
    let parallel: Vec<Vec<f64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = [1.0, 3.0]
            .iter()
            .map(|&f| {
                let instance = fmu.instantiate("par", false).unwrap();
                assert_send(&instance);
                let fmu = &fmu;
                scope.spawn(move || achilles_trajectory(instance, fmu, f))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(parallel, sequential);

    // The C fixture too.
    let dir = dahlquist();
    let fmu = Fmu::open(dir.path()).unwrap();
    let sequential: Vec<_> = [1.0, 2.0]
        .iter()
        .map(|&k| dahlquist_run(&fmu, k, 0.01, 100, false))
        .collect();
    let parallel: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = [1.0, 2.0]
            .iter()
            .map(|&k| {
                let fmu = &fmu;
                scope.spawn(move || dahlquist_run(fmu, k, 0.01, 100, false))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(parallel, sequential);
}

/// `Fmu::variable` and `Fmu::index_of` (by a hash of the name) find what the model
/// description's searches in document order find, for every variable and for a name that
/// is none.
#[test]
fn variables_by_name_are_the_descriptions() {
    let dir = achilles_dir();
    let fmu = Fmu::open(dir.path()).unwrap();
    let description = fmu.description();
    assert!(description.variables().len() > 10);
    for v in description.variables() {
        assert_eq!(fmu.variable(&v.name), description.variable(&v.name));
        assert_eq!(fmu.index_of(&v.name), description.index_of(&v.name));
    }
    assert_eq!(fmu.variable("no.such.variable"), None);
    assert_eq!(fmu.index_of("no.such.variable"), None);
}

#[test]
fn memory_refusal_names_the_limit_and_no_command_line_flag() {
    // 10000 points of 30 values: 2.3 MiB, over a 2 MiB limit
    let memory = fmi_importer::Memory::new(1e4, 30, "time, 29 values".into());
    let limit = 2 << 20;
    assert_eq!(memory.excess(2400000), None);
    let excess = memory.excess(limit).expect("2.3 MiB is over 2 MiB");
    assert_eq!(
        excess,
        "the run would hold 2.3 MiB for 10000 communication points (time, 29 values, 8 bytes \
         each), more than the limit of 2.0 MiB"
    );
    let message = memory.check(limit).expect_err("over the limit").to_string();
    assert!(message.starts_with(&excess), "{message}");
    // the importer is a library: the harness adds its flags (`--max-memory`)
    assert!(!message.contains("--"), "{message}");
    assert!(memory.check(2400000).is_ok());
}
