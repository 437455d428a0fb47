//! Compiles `src/fmi2_logger.c`: the FMI 2.0 logger callback is variadic
//! (`fmi2CallbackLogger`), which stable Rust cannot define; the C shim formats the message
//! with `vsnprintf` and forwards it to the crate's non-variadic sink.
fn main() {
    println!("cargo:rerun-if-changed=src/fmi2_logger.c");
    cc::Build::new()
        .file("src/fmi2_logger.c")
        .warnings(true)
        .compile("lockstep_fmi_shim");
}
