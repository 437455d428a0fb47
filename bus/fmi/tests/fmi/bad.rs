//! Broken FMUs and refused calls: each error's message says what is wrong.

use std::path::{Path, PathBuf};
use std::process::Command;

use lockstep_fmi::{Fmu, FmuError, Scalar};

use crate::support::{c_dir, edited_fmu, read_zip, scratch, test_fmu, write_zip};

fn load_err(path: &Path) -> FmuError {
    match Fmu::load(path, "bad") {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => {
            println!("{e}");
            e
        }
    }
}

fn assert_mentions(err: &FmuError, parts: &[&str]) {
    let msg = err.to_string();
    for p in parts {
        assert!(msg.contains(p), "message lacks {p:?}: {msg}");
    }
}

/// Builds the Failing test FMU (tests/c/failing.c, FMI 2.0) into a fresh directory;
/// `omit_do_step` leaves fmi2DoStep out of the binary.
pub fn failing_fmu(name: &str, omit_do_step: bool) -> PathBuf {
    let dir = scratch(name);
    let so = dir.join("Failing.so");
    let mut cc = Command::new("cc");
    cc.args([
        "-shared", "-fPIC", "-O1", "-Wall", "-Wextra", "-Werror", "-I",
    ])
    .arg(c_dir())
    .arg(c_dir().join("failing.c"))
    .arg("-o")
    .arg(&so);
    if omit_do_step {
        cc.arg("-DOMIT_DOSTEP");
    }
    let out = cc
        .output()
        .expect("cc (a C compiler) is needed for the Failing test FMU");
    assert!(
        out.status.success(),
        "cc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fmu = dir.join("Failing.fmu");
    write_zip(
        &fmu,
        &[
            (
                "modelDescription.xml".to_string(),
                std::fs::read(c_dir().join("failing.xml")).unwrap(),
            ),
            (
                "binaries/linux64/Failing.so".to_string(),
                std::fs::read(&so).unwrap(),
            ),
        ],
    );
    fmu
}

/// A broken-archive case: its name and the function that makes it.
pub type BadArchive = (&'static str, fn() -> PathBuf);

/// The broken archives `Fmu::load` refuses before it loads anything, each made by its
/// function below (and tested on its own there); describe.rs checks that
/// `read_description` refuses them with the same errors.
pub const BAD_ARCHIVES: [BadArchive; 9] = [
    ("missing file", missing_fmu),
    ("not a zip", not_a_zip_fmu),
    ("corrupt zip", corrupt_fmu),
    ("no modelDescription.xml", no_md_fmu),
    ("model exchange only", model_exchange_fmu),
    ("FMI 1.0", fmi1_fmu),
    ("malformed XML", malformed_fmu),
    ("missing attribute", no_attribute_fmu),
    ("no binary for this platform", no_binary_fmu),
];

fn missing_fmu() -> PathBuf {
    scratch("missing").join("nothing.fmu")
}

fn not_a_zip_fmu() -> PathBuf {
    let path = scratch("notzip").join("text.fmu");
    std::fs::write(&path, "this is not a zip file\n").unwrap();
    path
}

fn corrupt_fmu() -> PathBuf {
    let good = std::fs::read(test_fmu("2.0", "Dahlquist")).unwrap();
    let path = scratch("corrupt").join("cut.fmu");
    std::fs::write(&path, &good[..good.len() / 2]).unwrap();
    path
}

fn no_md_fmu() -> PathBuf {
    let path = scratch("nomd").join("empty.fmu");
    write_zip(
        &path,
        &[("readme.txt".to_string(), b"no model here".to_vec())],
    );
    path
}

fn model_exchange_fmu() -> PathBuf {
    // Our BouncingBall is co-simulation only; as <ModelExchange> the element makes it a
    // model-exchange-only FMU.
    edited_fmu("2.0", "BouncingBall", "me", |xml| {
        xml.replace("<CoSimulation", "<ModelExchange")
    })
}

fn fmi1_fmu() -> PathBuf {
    edited_fmu("2.0", "Dahlquist", "fmi1", |xml| {
        xml.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"")
    })
}

fn malformed_fmu() -> PathBuf {
    edited_fmu("3.0", "Dahlquist", "badxml", |xml| {
        xml.replace("</ModelVariables>", "")
    })
}

fn no_attribute_fmu() -> PathBuf {
    edited_fmu("2.0", "Dahlquist", "noattr", |xml| {
        xml.replacen("valueReference=\"3\"", "", 1)
    })
}

fn no_binary_fmu() -> PathBuf {
    let mut entries = read_zip(&test_fmu("2.0", "VanDerPol"));
    for (name, _) in entries.iter_mut() {
        *name = name.replace("binaries/linux64/", "binaries/darwin64/");
    }
    let path = scratch("nobin").join("VanDerPol.fmu");
    write_zip(&path, &entries);
    path
}

/// Our Dahlquist (FMI 3.0) with its binary replaced by bytes that are not an ELF file.
pub fn not_elf_fmu() -> PathBuf {
    let mut entries = read_zip(&test_fmu("3.0", "Dahlquist"));
    for (name, bytes) in entries.iter_mut() {
        if name.ends_with(".so") {
            *bytes = b"not an ELF file".to_vec();
        }
    }
    let path = scratch("noelf").join("Dahlquist.fmu");
    write_zip(&path, &entries);
    path
}

/// The Failing test FMU with a GUID its binary refuses in fmi2Instantiate.
pub fn wrong_guid_fmu() -> PathBuf {
    let good = failing_fmu("guid", false);
    let mut entries = read_zip(&good);
    let md = entries
        .iter_mut()
        .find(|(n, _)| n == "modelDescription.xml")
        .unwrap();
    md.1 = String::from_utf8(md.1.clone())
        .unwrap()
        .replace("{8d3c2f49-failing-fmu-lockstep-fmi}", "{wrong}")
        .into_bytes();
    let path = scratch("guid").join("Failing.fmu");
    write_zip(&path, &entries);
    path
}

#[test]
fn missing_file() {
    let err = load_err(&missing_fmu());
    assert!(matches!(err, FmuError::NotFound { .. }), "{err:?}");
    assert_mentions(&err, &["nothing.fmu", "no such file"]);
}

#[test]
fn not_a_zip() {
    let err = load_err(&not_a_zip_fmu());
    assert!(matches!(err, FmuError::NotAZip { .. }), "{err:?}");
    assert_mentions(&err, &["text.fmu", "not a zip archive"]);
}

#[test]
fn corrupt_zip() {
    let err = load_err(&corrupt_fmu());
    assert!(matches!(err, FmuError::Corrupt { .. }), "{err:?}");
    assert_mentions(&err, &["cut.fmu", "corrupt zip archive"]);
}

#[test]
fn zip_without_model_description() {
    let err = load_err(&no_md_fmu());
    assert!(
        matches!(err, FmuError::NoModelDescription { .. }),
        "{err:?}"
    );
    assert_mentions(&err, &["empty.fmu", "no modelDescription.xml"]);
}

#[test]
fn model_exchange_only() {
    let err = load_err(&model_exchange_fmu());
    assert!(
        matches!(
            err,
            FmuError::NotCoSimulation {
                model_exchange: true,
                ..
            }
        ),
        "{err:?}"
    );
    assert_mentions(
        &err,
        &[
            "BouncingBall.fmu",
            "not a co-simulation FMU",
            "model-exchange-only",
        ],
    );
}

#[test]
fn fmi_1_0_is_refused() {
    let err = load_err(&fmi1_fmu());
    assert!(
        matches!(&err, FmuError::UnsupportedVersion { found, .. } if found == "1.0"),
        "{err:?}"
    );
    assert_mentions(&err, &["Dahlquist.fmu", "unsupported FMI version \"1.0\""]);
}

#[test]
fn malformed_model_description() {
    let err = load_err(&malformed_fmu());
    assert!(
        matches!(err, FmuError::BadModelDescription { .. }),
        "{err:?}"
    );
    assert_mentions(&err, &["Dahlquist.fmu", "bad modelDescription.xml"]);
    // roxmltree names the position of the mismatched end tag.
    assert!(
        err.to_string().contains("ModelVariables") && err.to_string().contains(':'),
        "{err}"
    );
}

#[test]
fn missing_attribute_names_its_line() {
    let err = load_err(&no_attribute_fmu());
    assert!(
        matches!(err, FmuError::BadModelDescription { .. }),
        "{err:?}"
    );
    assert_mentions(&err, &["line ", "variable \"k\" has no valueReference"]);
}

#[test]
fn no_binary_for_this_platform() {
    let err = load_err(&no_binary_fmu());
    assert!(matches!(err, FmuError::NoBinary { .. }), "{err:?}");
    assert_mentions(
        &err,
        &["VanDerPol.fmu", "binaries/linux64/VanDerPol.so", "darwin64"],
    );
}

#[test]
fn missing_function() {
    let err = load_err(&failing_fmu("nodostep", true));
    assert!(
        matches!(&err, FmuError::MissingFunction { name, .. } if name == "fmi2DoStep"),
        "{err:?}"
    );
    assert_mentions(&err, &["Failing.fmu", "does not export fmi2DoStep"]);
}

fn set_err(fmu: &mut Fmu, name: &str, value: Scalar) -> FmuError {
    let err = fmu.set_start(name, value).expect_err("set_start succeeded");
    println!("{err}");
    err
}

#[test]
fn unknown_variable_lists_candidates() {
    for version in ["2.0", "3.0"] {
        let mut fmu = Fmu::load(&test_fmu(version, "BouncingBall"), "bb").unwrap();
        let err = set_err(&mut fmu, "gravity", Scalar::F64(-9.81));
        assert!(
            matches!(&err, FmuError::UnknownVariable { known, .. } if known == &["h", "v", "g", "e"]),
            "{err:?}"
        );
        assert_mentions(
            &err,
            &["BouncingBall.fmu", "no variable \"gravity\"", "h, v, g, e"],
        );
    }
}

#[test]
fn type_mismatch() {
    let mut fmu = Fmu::load(&test_fmu("2.0", "BouncingBall"), "bb").unwrap();
    let err = set_err(&mut fmu, "e", Scalar::Bool(true));
    assert!(matches!(err, FmuError::TypeMismatch { .. }), "{err:?}");
    assert_mentions(&err, &["variable \"e\" is Real, got Boolean true"]);
    let mut fmu = Fmu::load(&test_fmu("3.0", "BouncingBall"), "bb").unwrap();
    let err = set_err(&mut fmu, "g", Scalar::I64(-10));
    assert_mentions(&err, &["variable \"g\" is Float64, got Int64 -10"]);
}

#[test]
fn out_of_range_names_both_limits() {
    for version in ["2.0", "3.0"] {
        let mut fmu = Fmu::load(&test_fmu(version, "BouncingBall"), "bb").unwrap();
        let err = set_err(&mut fmu, "e", Scalar::F64(1.5));
        assert!(
            matches!(
                err,
                FmuError::OutOfRange {
                    min: Some(0.5),
                    max: Some(1.0),
                    ..
                }
            ),
            "{err:?}"
        );
        assert_mentions(
            &err,
            &["value 1.5 for variable \"e\" is out of range [0.5, 1]"],
        );
        // In range: accepted, and the FMU bounces with it.
        fmu.set_start("e", Scalar::F64(0.9)).unwrap();
        fmu.initialize(0.0, None).unwrap();
        assert_eq!(fmu.get("e").unwrap(), Scalar::F64(0.9));
    }
    // Integers: the declared range, then int32's own.
    let mut fmu = Fmu::load(&failing_fmu("range", false), "range").unwrap();
    let err = set_err(&mut fmu, "fail_status", Scalar::I64(7));
    assert_mentions(
        &err,
        &["value 7 for variable \"fail_status\" is out of range [2, 4]"],
    );
    let err = set_err(&mut fmu, "fail_status", Scalar::I64(1 << 40));
    assert_mentions(&err, &["out of range [-2147483648, 2147483647]"]);
    fmu.set_start("fail_status", Scalar::U64(4)).unwrap();
    assert_eq!(fmu.get("fail_status").unwrap(), Scalar::I64(4));
}

#[test]
fn not_settable() {
    let mut fmu = Fmu::load(&test_fmu("2.0", "BouncingBall"), "bb").unwrap();
    let err = set_err(&mut fmu, "v_min", Scalar::F64(0.2));
    assert!(matches!(err, FmuError::NotSettable { .. }), "{err:?}");
    assert_mentions(
        &err,
        &["\"v_min\" (causality local, variability constant) cannot be set"],
    );
    let err = set_err(&mut fmu, "h", Scalar::F64(2.0));
    assert_mentions(
        &err,
        &["\"h\" (causality output, variability continuous) cannot be set"],
    );
}

#[test]
fn unsupported_type_is_refused_by_name() {
    let mut fmu = Fmu::load(&test_fmu("3.0", "Feedthrough"), "ft").unwrap();
    let err = set_err(&mut fmu, "Float32_continuous_input", Scalar::F64(1.0));
    assert!(matches!(err, FmuError::UnsupportedType { .. }), "{err:?}");
    assert_mentions(&err, &["\"Float32_continuous_input\" is of type Float32"]);
    assert!(fmu.description().variable("String_input").is_none());
    assert!(fmu
        .description()
        .unsupported
        .iter()
        .any(|u| u.name == "String_input" && u.type_name == "String"));
}

/// Stair's counter reaches 10 at t = 9 and the FMU then ends the simulation (tests/c/models.c:
/// FMI 2.0 fmi2Discard, FMI 3.0 terminateSimulation with fmi3OK), for good.
#[test]
fn stair_ends_the_simulation_at_9() {
    for version in ["2.0", "3.0"] {
        let mut fmu = Fmu::load(&test_fmu(version, "Stair"), "stair").unwrap();
        fmu.initialize(0.0, None).unwrap();
        let h = 0.2;
        let mut k = 0;
        let err = loop {
            match fmu.do_step(k as f64 * h, h) {
                Ok(()) => k += 1,
                Err(e) => break e,
            }
            assert!(k < 100, "{version}: no end");
        };
        println!("{err}");
        assert_eq!(k, 44, "{version}: the step from t=8.8 ends it");
        match version {
            "2.0" => {
                assert!(matches!(err, FmuError::Status { .. }), "{err:?}");
                assert_mentions(
                    &err,
                    &[
                        "Stair.fmu",
                        "fmi2DoStep at t=8.8",
                        "h=0.2",
                        "returned fmi2Discard",
                        "Discard [logStatusDiscard] fmi2DoStep at t=8.8 with h=0.2: Stair ends \
                         the simulation at t=9",
                    ],
                );
            }
            _ => {
                assert!(matches!(err, FmuError::Terminated { .. }), "{err:?}");
                assert_mentions(
                    &err,
                    &[
                        "Stair.fmu",
                        "fmi3DoStep at t=8.8",
                        "h=0.2",
                        "terminateSimulation",
                        "OK [logTerminate] fmi3DoStep at t=8.8 with h=0.2: Stair ends the \
                         simulation at t=9",
                    ],
                );
            }
        }
        // The simulation stays ended: the next step ends it again.
        let again = fmu.do_step(9.0, h).unwrap_err();
        println!("{again}");
        assert_mentions(&again, &["Stair ended the simulation at t=9"]);
        assert_eq!(fmu.get("counter").unwrap(), Scalar::I64(10), "{version}");
    }
}

fn failing_step(name: &str, status: i64) -> (FmuError, Fmu) {
    let mut fmu = Fmu::load(&failing_fmu(name, false), "failing").unwrap();
    fmu.set_start("fail_at", Scalar::F64(0.25)).unwrap();
    fmu.set_start("fail_status", Scalar::I64(status)).unwrap();
    fmu.initialize(0.0, None).unwrap();
    fmu.do_step(0.0, 0.1).unwrap();
    fmu.do_step(0.1, 0.1).unwrap();
    let mut y = [0.0];
    fmu.get_f64(&[4], &mut y).unwrap();
    assert_eq!(y[0], 0.1 + 0.1);
    let err = fmu
        .do_step(0.2, 0.1)
        .expect_err("the step past fail_at succeeded");
    println!("{err}");
    (err, fmu)
}

#[test]
fn do_step_error_carries_the_fmus_log() {
    let (err, mut fmu) = failing_step("error", 3);
    assert!(
        matches!(&err, FmuError::Status { call: "fmi2DoStep", status, .. } if status == "fmi2Error"),
        "{err:?}"
    );
    // The logger's printf-style message arrives formatted (src/fmi2_logger.c).
    assert_mentions(
        &err,
        &[
            "Failing.fmu",
            "fmi2DoStep at t=0.2 with h=0.1 returned fmi2Error",
            "Error [logStatusError] fmi2DoStep at t=0.2 with h=0.1: failing on purpose (fail_at=0.25)",
        ],
    );
    // After fmi2Error the instance takes no more calls (but is still freed on drop).
    let again = fmu.do_step(0.3, 0.1).unwrap_err();
    println!("{again}");
    assert!(matches!(again, FmuError::Unusable { .. }), "{again:?}");
    assert_mentions(&again, &["unusable after an earlier fmi2Error"]);
}

#[test]
fn do_step_fatal_and_discard() {
    let (err, fmu) = failing_step("fatal", 4);
    assert_mentions(
        &err,
        &[
            "returned fmi2Fatal",
            "Fatal [logStatusError] fmi2DoStep at t=0.2",
        ],
    );
    drop(fmu); // no fmi2Terminate/fmi2FreeInstance after Fatal
    let (err, mut fmu) = failing_step("discard", 2);
    assert_mentions(&err, &["returned fmi2Discard", "Discard [logStatusError]"]);
    // Discard leaves the instance usable.
    let mut y = [0.0];
    fmu.get_f64(&[4], &mut y).unwrap();
    assert_eq!(y[0], 0.2);
}

#[test]
fn binary_that_does_not_load() {
    let err = load_err(&not_elf_fmu());
    assert!(matches!(err, FmuError::Load { .. }), "{err:?}");
    assert_mentions(
        &err,
        &[
            "Dahlquist.fmu",
            "cannot load binaries/x86_64-linux/Dahlquist.so",
        ],
    );
}

#[test]
fn instantiate_failure_carries_the_fmus_log() {
    let err = load_err(&wrong_guid_fmu());
    assert!(
        matches!(
            err,
            FmuError::Instantiate {
                call: "fmi2Instantiate",
                ..
            }
        ),
        "{err:?}"
    );
    assert_mentions(
        &err,
        &[
            "fmi2Instantiate returned NULL",
            "Error [logStatusError] Failing: wrong fmuType or GUID \"{wrong}\"",
        ],
    );
}
