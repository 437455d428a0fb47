//! Our test FMUs themselves: the archives build.sh makes, the models' equations (each model
//! against a Rust replica of its forward-Euler integration, bit for bit) and the plumbing's
//! refusals.

use lockstep_fmi::{Fmu, FmuError, Scalar};

use crate::support::{c_dir, read_zip, test_fmu, MODELS};

#[test]
fn every_test_fmu_has_the_standard_layout() {
    let mut all: Vec<(&str, &str, String)> = Vec::new();
    for model in MODELS {
        all.push(("2.0", model, format!("{model}/FMI2.xml")));
        all.push(("3.0", model, format!("{model}/FMI3.xml")));
    }
    all.push(("2.0", "Failing", "failing.xml".to_string()));
    for (version, model, xml) in all {
        let entries = read_zip(&test_fmu(version, model));
        let names: Vec<&str> = entries.iter().map(|(n, _)| n.as_str()).collect();
        let platform = if version == "2.0" {
            "linux64"
        } else {
            "x86_64-linux"
        };
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                &format!("binaries/{platform}/{model}.so")
            ],
            "{version} {model}"
        );
        assert_eq!(
            entries[0].1,
            std::fs::read(c_dir().join(&xml)).unwrap(),
            "{version} {model}: the archive's modelDescription.xml is {xml}"
        );
        assert_eq!(&entries[1].1[..4], b"\x7fELF", "{version} {model}");
        let fmu = Fmu::load(&test_fmu(version, model), "layout").unwrap();
        assert_eq!(fmu.description().model_identifier, model);
        assert_eq!(
            fmu.description().can_serialize_state,
            model != "Failing",
            "{version} {model}"
        );
    }
}

const DT: f64 = 1e-3;

/// Runs `n` steps of `h` and returns the Float64 outputs after each, as bits.
fn run_f64(version: &str, model: &str, h: f64, n: usize, vrs: &[u32]) -> Vec<Vec<u64>> {
    let mut fmu = Fmu::load(&test_fmu(version, model), "replica").unwrap();
    fmu.initialize(0.0, None).unwrap();
    let mut out = Vec::new();
    for k in 0..n {
        fmu.do_step(k as f64 * h, h).unwrap();
        let mut y = vec![0.0; vrs.len()];
        fmu.get_f64(vrs, &mut y).unwrap();
        out.push(y.iter().map(|v| v.to_bits()).collect());
    }
    out
}

/// `substeps` forward-Euler steps of DT per communication step, `n` of them, of `f`.
fn replica<const N: usize>(
    mut x: [f64; N],
    substeps: usize,
    n: usize,
    mut f: impl FnMut(&mut [f64; N]),
) -> Vec<Vec<u64>> {
    (0..n)
        .map(|_| {
            for _ in 0..substeps {
                f(&mut x);
            }
            x.iter().map(|v| v.to_bits()).collect()
        })
        .collect()
}

#[test]
fn models_follow_their_equations() {
    for version in ["2.0", "3.0"] {
        // VanDerPol: der(x0) = x1, der(x1) = mu (1 - x0^2) x1 - x0 + u, mu = 1, u = 0.
        let (mu, u) = (1.0, 0.0);
        let expected = replica([2.0, 0.0], 10, 1000, |x| {
            let d0 = x[1];
            let d1 = mu * (1.0 - x[0] * x[0]) * x[1] - x[0] + u;
            x[0] += DT * d0;
            x[1] += DT * d1;
        });
        assert_eq!(
            run_f64(version, "VanDerPol", 0.01, 1000, &[1, 3]),
            expected,
            "{version} VanDerPol"
        );
        // Dahlquist: der(x) = -k x, k = 1.
        let k = 1.0;
        let expected = replica([1.0], 100, 50, |x| x[0] += DT * (-k * x[0]));
        assert_eq!(
            run_f64(version, "Dahlquist", 0.1, 50, &[1]),
            expected,
            "{version} Dahlquist"
        );
        // BouncingBall: der(h) = v, der(v) = g; bounce with e, rest below v_min.
        let (g, e, v_min) = (-9.81, 0.7, 0.1);
        let mut bounces = 0;
        let expected = replica([1.0, 0.0], 10, 300, |x| {
            let (dh, dv) = (x[1], g);
            x[0] += DT * dh;
            x[1] += DT * dv;
            if x[0] <= 0.0 && x[1] < 0.0 {
                x[0] = 0.0;
                x[1] *= -e; // = -e v (IEEE multiplication commutes)
                if x[1] < v_min {
                    x[1] = 0.0;
                }
                bounces += 1;
            }
        });
        assert!(bounces > 5, "the ball bounced {bounces} times in 3 s");
        assert_eq!(
            run_f64(version, "BouncingBall", 0.01, 300, &[1, 3]),
            expected,
            "{version} BouncingBall"
        );
        // Stair: 1 + the whole seconds passed.
        let mut fmu = Fmu::load(&test_fmu(version, "Stair"), "stair").unwrap();
        fmu.initialize(0.0, None).unwrap();
        assert_eq!(fmu.get("counter").unwrap(), Scalar::I64(1));
        for k in 0..44 {
            fmu.do_step(k as f64 * 0.2, 0.2).unwrap();
            let whole_seconds = ((k + 1) * 2 / 10) as i64;
            assert_eq!(
                fmu.get("counter").unwrap(),
                Scalar::I64(1 + whole_seconds),
                "{version} Stair after step {k}"
            );
        }
    }
}

fn step_err(fmu: &mut Fmu, t: f64, h: f64) -> FmuError {
    let err = fmu.do_step(t, h).expect_err("the step succeeded");
    println!("{err}");
    err
}

/// The fixed internal step: a communication step that is no multiple of 1e-3 s, or from
/// another time than the FMU's, is an Error the FMU explains in its log.
#[test]
fn do_step_refuses_steps_off_the_internal_grid() {
    for version in ["2.0", "3.0"] {
        let v = version.chars().next().unwrap();
        let mut fmu = Fmu::load(&test_fmu(version, "Dahlquist"), "grid").unwrap();
        fmu.initialize(0.0, None).unwrap();
        fmu.do_step(0.0, 0.002).unwrap();
        let msg = step_err(&mut fmu, 0.002, 0.0015).to_string();
        assert!(
            msg.contains(&format!("returned fmi{v}Error")),
            "{version}: {msg}"
        );
        assert!(
            msg.contains(&format!(
                "Error [logStatusError] fmi{v}DoStep: communicationStepSize 0.0015 is not a \
                 positive integer multiple of the internal step 0.001"
            )),
            "{version}: {msg}"
        );
        let mut fmu = Fmu::load(&test_fmu(version, "Dahlquist"), "grid").unwrap();
        fmu.initialize(0.0, None).unwrap();
        let msg = step_err(&mut fmu, 0.5, 0.1).to_string();
        assert!(
            msg.contains("currentCommunicationPoint 0.5 is not the FMU's time 0"),
            "{version}: {msg}"
        );
    }
}

/// The FMUs check what lockstep-fmi checks too (its own checks come first): e's range and
/// what may be set when, through the value-reference API that bypasses them.
#[test]
fn the_fmus_refuse_bad_sets_themselves() {
    for version in ["2.0", "3.0"] {
        let v = version.chars().next().unwrap();
        let mut fmu = Fmu::load(&test_fmu(version, "BouncingBall"), "sets").unwrap();
        let call = if v == '2' {
            "fmi2SetReal"
        } else {
            "fmi3SetFloat64"
        };
        let err = fmu.set_f64(&[6], &[1.5]).unwrap_err().to_string();
        println!("{err}");
        assert!(
            err.contains(&format!("{call} returned fmi{v}Error"))
                && err.contains("the value for value reference 6 is out of range"),
            "{version}: {err}"
        );
        let mut fmu = Fmu::load(&test_fmu(version, "BouncingBall"), "sets").unwrap();
        fmu.initialize(0.0, None).unwrap();
        // g is fixed: not after initialisation; e is tunable: still.
        let err = fmu.set_f64(&[5], &[-1.0]).unwrap_err().to_string();
        println!("{err}");
        assert!(
            err.contains("the variable with value reference 5 cannot be set now"),
            "{version}: {err}"
        );
        let mut fmu = Fmu::load(&test_fmu(version, "BouncingBall"), "sets").unwrap();
        fmu.initialize(0.0, None).unwrap();
        fmu.set_f64(&[6], &[0.9]).unwrap();
        let err = fmu.set_f64(&[1], &[2.0]).unwrap_err().to_string();
        assert!(
            err.contains("the variable with value reference 1 cannot be set now"),
            "{version}: {err}"
        );
        let mut fmu = Fmu::load(&test_fmu(version, "BouncingBall"), "sets").unwrap();
        let err = fmu.set_f64(&[99], &[2.0]).unwrap_err().to_string();
        println!("{err}");
        assert!(
            err.contains(&format!(
                "no {} variable has value reference 99",
                if v == '2' { "Real" } else { "Float64" }
            )),
            "{version}: {err}"
        );
    }
}

/// Serialised states are checked: bytes of another model are refused with a reason.
#[test]
fn foreign_state_bytes_are_refused() {
    for version in ["2.0", "3.0"] {
        let mut a = Fmu::load(&test_fmu(version, "Dahlquist"), "a").unwrap();
        a.initialize(0.0, None).unwrap();
        let bytes = a.serialize_state().unwrap();
        let mut b = Fmu::load(&test_fmu(version, "VanDerPol"), "b").unwrap();
        b.initialize(0.0, None).unwrap();
        let err = b.deserialize_state(&bytes).unwrap_err().to_string();
        println!("{err}");
        assert!(err.contains("a VanDerPol state has"), "{version}: {err}");
        let mut c = Fmu::load(&test_fmu(version, "Dahlquist"), "c").unwrap();
        c.initialize(0.0, None).unwrap();
        let mut wrong = bytes.clone();
        wrong[0] = b'X';
        let err = c.deserialize_state(&wrong).unwrap_err().to_string();
        println!("{err}");
        assert!(
            err.contains("the bytes are not a serialized Dahlquist state"),
            "{version}: {err}"
        );
    }
}
