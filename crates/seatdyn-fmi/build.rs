//! Compiles the C half of the FMU logger callback (a variadic function, which stable
//! Rust cannot define).
fn main() {
    println!("cargo:rerun-if-changed=src/logger.c");
    cc::Build::new().file("src/logger.c").warnings(true).compile("seatdyn_fmi_logger");
}
