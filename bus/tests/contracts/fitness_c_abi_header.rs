//! `bus/include/lockstep.h` is the C ABI's header as `lockstep::ffi::C_HEADER` gives it, and a
//! C compiler accepts it (regenerate with `LOCKSTEP_BLESS=1 cargo test -p lockstep --test contracts fitness_c_abi_header`).

use std::path::PathBuf;

fn header_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("include/lockstep.h")
}

#[test]
fn checked_in_header_is_current() {
    if std::env::var_os("LOCKSTEP_BLESS").is_some() {
        std::fs::write(header_path(), lockstep::ffi::C_HEADER).unwrap();
    }
    let actual = std::fs::read_to_string(header_path()).unwrap_or_default();
    assert!(
        actual == lockstep::ffi::C_HEADER,
        "{} is stale; regenerate with `LOCKSTEP_BLESS=1 cargo test -p lockstep --test contracts fitness_c_abi_header`",
        header_path().display()
    );
}

/// The header compiles, and its struct has the layout of `lockstep::ffi::LsParticipant`.
#[test]
fn header_compiles_and_the_struct_layout_matches_rust() {
    let dir = std::env::temp_dir().join(format!("lockstep-abi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let probe = dir.join("probe.c");
    let size = core::mem::size_of::<lockstep::ffi::LsParticipant>();
    let step = core::mem::offset_of!(lockstep::ffi::LsParticipant, step);
    let user = core::mem::offset_of!(lockstep::ffi::LsParticipant, user);
    std::fs::write(
        &probe,
        format!(
            "#include \"lockstep.h\"\n\
             _Static_assert(sizeof(ls_participant) == {size}, \"size\");\n\
             _Static_assert(offsetof(ls_participant, step) == {step}, \"step\");\n\
             _Static_assert(offsetof(ls_participant, user) == {user}, \"user\");\n\
             _Static_assert(LS_ABI_VERSION == {}, \"version\");\n",
            lockstep::ffi::ABI_VERSION
        ),
    )
    .unwrap();
    let o = std::process::Command::new("cc")
        .args(["-std=c11", "-fsyntax-only", "-Wall", "-Werror", "-I"])
        .arg(header_path().parent().unwrap())
        .arg(&probe)
        .output()
        .expect("a C compiler `cc`");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}
