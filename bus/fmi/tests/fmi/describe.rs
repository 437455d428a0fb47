//! `read_description` and `ModelDescription::check_start`: the checks of `Fmu::load` and
//! `Fmu::set_start` without running any of the FMU's code, with the same errors.

use std::path::{Path, PathBuf};

use lockstep_fmi::{read_description, Fmu, FmuError, Scalar};

use crate::bad::{failing_fmu, not_elf_fmu, wrong_guid_fmu, BAD_ARCHIVES};
use crate::support::{test_fmu, MODELS};

#[test]
fn read_description_equals_the_loaded_description() {
    for version in ["2.0", "3.0"] {
        for model in MODELS {
            let path = test_fmu(version, model);
            let md = read_description(&path).unwrap();
            let fmu = Fmu::load(&path, "x").unwrap();
            assert_eq!(&md, fmu.description(), "{version} {model}");
            assert_eq!(md.model_identifier, model);
        }
    }
    let path = failing_fmu("describe", false);
    assert_eq!(
        &read_description(&path).unwrap(),
        Fmu::load(&path, "x").unwrap().description()
    );
}

#[test]
fn read_description_refuses_bad_archives_as_load_does() {
    for (case, make) in BAD_ARCHIVES {
        let path = make();
        let described = read_description(&path).expect_err(case);
        let loaded = match Fmu::load(&path, "x") {
            Ok(_) => panic!("{case}: {} loaded", path.display()),
            Err(e) => e,
        };
        println!("{case}: {described}");
        assert_eq!(described.to_string(), loaded.to_string(), "{case}");
        assert_eq!(format!("{described:?}"), format!("{loaded:?}"), "{case}");
        let file = path.file_name().unwrap().to_str().unwrap();
        assert!(described.to_string().contains(file), "{case}: {described}");
    }
}

#[test]
fn read_description_lists_the_platforms_without_unpacking() {
    let (_, make) = BAD_ARCHIVES
        .iter()
        .find(|(case, _)| *case == "no binary for this platform")
        .unwrap();
    let err = read_description(&make()).unwrap_err();
    assert!(
        matches!(
            &err,
            FmuError::NoBinary { expected, platforms, .. }
                if expected == "binaries/linux64/VanDerPol.so" && platforms == &["darwin64"]
        ),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("binaries/linux64/VanDerPol.so"),
        "{err}"
    );
}

/// FMUs that `load` refuses only once it runs their code (dlopen, symbol lookup,
/// instantiate): `read_description` does not run it, so it reads them.
#[test]
fn read_description_runs_none_of_the_fmus_code() {
    let cases: [(&str, PathBuf, &str); 3] = [
        (
            "not an ELF file",
            not_elf_fmu(),
            "cannot load binaries/x86_64-linux/Dahlquist.so",
        ),
        (
            "no fmi2DoStep",
            failing_fmu("describe-nodostep", true),
            "does not export fmi2DoStep",
        ),
        (
            "wrong GUID",
            wrong_guid_fmu(),
            "fmi2Instantiate returned NULL",
        ),
    ];
    for (case, path, load_says) in cases {
        let md = read_description(&path).unwrap_or_else(|e| panic!("{case}: {e}"));
        assert!(!md.variables.is_empty(), "{case}");
        let err = match Fmu::load(&path, "x") {
            Ok(_) => panic!("{case}: loaded"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains(load_says), "{case}: {err}");
    }
}

/// `check_start` on `path`'s description and `set_start` on a loaded instance give the
/// same result; returns check_start's.
fn both(path: &Path, name: &str, value: Scalar) -> Result<Scalar, FmuError> {
    let md = read_description(path).unwrap();
    let checked = md.check_start(path, name, value);
    let mut fmu = Fmu::load(path, "x").unwrap();
    let set = fmu.set_start(name, value);
    match (&checked, &set) {
        (Ok(_), Ok(())) => {}
        (Err(c), Err(s)) => {
            println!("{c}");
            assert_eq!(c.to_string(), s.to_string(), "{name} = {value:?}");
            assert_eq!(format!("{c:?}"), format!("{s:?}"), "{name} = {value:?}");
        }
        _ => panic!("{name} = {value:?}: check_start {checked:?}, set_start {set:?}"),
    }
    checked
}

#[test]
fn check_start_refuses_what_set_start_refuses() {
    let failing = failing_fmu("describe-range", false);
    let bb2 = test_fmu("2.0", "BouncingBall");
    let bb3 = test_fmu("3.0", "BouncingBall");
    let ft3 = test_fmu("3.0", "Feedthrough");
    let cases: [(&Path, &str, Scalar, &str); 10] = [
        (
            &bb2,
            "gravity",
            Scalar::F64(-9.81),
            "no variable \"gravity\"",
        ),
        (&bb3, "gravity", Scalar::F64(-9.81), "h, v, g, e"),
        (
            &ft3,
            "Float32_continuous_input",
            Scalar::F64(1.0),
            "\"Float32_continuous_input\" is of type Float32",
        ),
        (
            &bb2,
            "v_min",
            Scalar::F64(0.2),
            "\"v_min\" (causality local, variability constant) cannot be set",
        ),
        (
            &bb2,
            "h",
            Scalar::F64(2.0),
            "\"h\" (causality output, variability continuous) cannot be set",
        ),
        (
            &bb2,
            "e",
            Scalar::Bool(true),
            "variable \"e\" is Real, got Boolean true",
        ),
        (
            &bb3,
            "g",
            Scalar::I64(-10),
            "variable \"g\" is Float64, got Int64 -10",
        ),
        (
            &bb3,
            "e",
            Scalar::F64(1.5),
            "value 1.5 for variable \"e\" is out of range [0.5, 1]",
        ),
        (
            &failing,
            "fail_status",
            Scalar::I64(7),
            "value 7 for variable \"fail_status\" is out of range [2, 4]",
        ),
        (
            &failing,
            "fail_status",
            Scalar::I64(1 << 40),
            "out of range [-2147483648, 2147483647]",
        ),
    ];
    for (path, name, value, says) in cases {
        let err = both(path, name, value).expect_err(name).to_string();
        assert!(err.contains(says), "{name}: {err}");
        let file = path.file_name().unwrap().to_str().unwrap();
        assert!(err.contains(file), "{name}: {err}");
    }
}

#[test]
fn check_start_returns_the_value_set_start_sets() {
    let bb = test_fmu("2.0", "BouncingBall");
    assert_eq!(both(&bb, "e", Scalar::F64(0.9)).unwrap(), Scalar::F64(0.9));
    // Int32 takes a U64 in range, as an I64.
    let failing = failing_fmu("describe-fit", false);
    assert_eq!(
        both(&failing, "fail_status", Scalar::U64(4)).unwrap(),
        Scalar::I64(4)
    );
}
