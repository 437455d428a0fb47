//! Serialised FMU state: VanDerPol (2.0 and 3.0) run to step 500, serialised, run on to 1000;
//! a new instance restored from the bytes repeats steps 500..1000 bit for bit.

use lockstep_fmi::Fmu;

use crate::support::test_fmu;

const H: f64 = 0.01;

fn outputs(fmu: &mut Fmu, vrs: &[u32]) -> Vec<u64> {
    let mut out = vec![0.0; vrs.len()];
    fmu.get_f64(vrs, &mut out).unwrap();
    out.iter().map(|x| x.to_bits()).collect()
}

/// Steps `from..to` (t = k*H) and returns the outputs after each.
fn run(fmu: &mut Fmu, vrs: &[u32], from: usize, to: usize) -> Vec<Vec<u64>> {
    (from..to)
        .map(|k| {
            fmu.do_step(k as f64 * H, H).unwrap();
            outputs(fmu, vrs)
        })
        .collect()
}

#[test]
fn vanderpol_state_round_trip_is_bit_identical() {
    for version in ["2.0", "3.0"] {
        let path = test_fmu(version, "VanDerPol");
        let mut a = Fmu::load(&path, "a").unwrap();
        assert!(
            a.description().can_serialize_state,
            "{version}: VanDerPol declares canSerializeFMUstate"
        );
        let vrs: Vec<u32> = a
            .description()
            .outputs()
            .map(|v| v.value_reference)
            .collect();
        assert_eq!(vrs.len(), 2, "{version}: x0, x1");
        a.initialize(0.0, None).unwrap();
        run(&mut a, &vrs, 0, 500);
        let at_500 = outputs(&mut a, &vrs);
        let bytes = a.serialize_state().unwrap();
        assert!(!bytes.is_empty());
        let expected = run(&mut a, &vrs, 500, 1000);

        let mut b = Fmu::load(&path, "b").unwrap();
        b.initialize(0.0, None).unwrap();
        assert_ne!(
            outputs(&mut b, &vrs),
            at_500,
            "{version}: a fresh instance is not already at t=5"
        );
        b.deserialize_state(&bytes).unwrap();
        assert_eq!(
            outputs(&mut b, &vrs),
            at_500,
            "{version}: restored outputs at t=5"
        );
        let replay = run(&mut b, &vrs, 500, 1000);
        assert_eq!(
            replay, expected,
            "{version}: steps 500..1000 after restoring"
        );
    }
}

#[test]
fn state_bytes_are_refused_when_serialization_is_not_declared() {
    // The FMI 2.0 Failing test FMU declares no state capabilities.
    let path = crate::bad::failing_fmu("state", false);
    let mut fmu = Fmu::load(&path, "nostate").unwrap();
    let err = fmu.serialize_state().unwrap_err();
    println!("{err}");
    assert!(
        matches!(err, lockstep_fmi::FmuError::StateNotSupported { .. }),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("cannot serialize its state"),
        "{err}"
    );
}
