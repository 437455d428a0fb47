//! The bus's Python package installed by `pip` into a fresh virtual environment serves the
//! example's controller from a directory outside the repository, with no `sys.path` edit and
//! nothing but the package and the generated schema module: the record is the Rust
//! controller's, byte for byte.

use super::foreign_participants::{example, record_hash, run, scenario, stderr, Scratch};
use std::process::Command;

fn ok(cmd: &mut Command) {
    let o = cmd.output().expect("spawn");
    assert!(
        o.status.success(),
        "{cmd:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_participant_outside_the_repository_runs_on_the_pip_installed_package() {
    let s = Scratch::new("installed-package");
    let venv = s.0.join("venv");
    ok(Command::new("python3").arg("-m").arg("venv").arg(&venv));
    let bus_python = example().join("../../bus/python");
    // As a user installs it: pip builds the package in isolation (setuptools from PyPI),
    // `--no-deps` because a participant needs only the standard library.
    ok(Command::new(venv.join("bin/python"))
        .args(["-m", "pip", "install", "-q", "--no-deps"])
        .arg(&bus_python));
    // The participant's own directory: the controller and its generated schema, copied.
    let mine = s.0.join("my-controller");
    std::fs::create_dir_all(&mine).unwrap();
    for f in ["controller.py", "spring_mass_schema.py"] {
        let text = std::fs::read_to_string(example().join("python").join(f)).unwrap();
        assert!(!text.contains("sys.path"), "{f} edits sys.path");
        std::fs::write(mine.join(f), text).unwrap();
    }
    // The package is found by the venv's interpreter alone, not from the repository.
    let where_ = Command::new(venv.join("bin/python"))
        .args(["-c", "import lockstep; print(lockstep.__file__)"])
        .current_dir(&mine)
        .output()
        .unwrap();
    let path = String::from_utf8_lossy(&where_.stdout).into_owned();
    assert!(
        path.starts_with(venv.to_str().unwrap()),
        "lockstep imported from {path}"
    );

    let rust_out = s.0.join("rust");
    let o = run(&scenario(&s.0, "rust", None, ""), &rust_out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let python = venv.join("bin/python");
    let exec = [python.to_str().unwrap(), "controller.py"];
    let py_out = s.0.join("python");
    let o = run(&scenario(&mine, "python", Some(&exec), ""), &py_out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(record_hash(&py_out), record_hash(&rust_out));
}
