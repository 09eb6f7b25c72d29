//! Models shared by several test files.

/// The 2-DOF chain base - k1, c1 - m1 (14.6 kg) - k2, c2 - m2 (70 kg) with gravity
/// `g`, as model-file text (no excitation, no output settings).
pub fn two_dof_chain(g: f64) -> String {
    format!(
        r#"[model]
gravity = {g:?}
[nodes.base]
kind = "base"
[nodes.m1]
mass = 14.6
[nodes.m2]
mass = 70.0
[elements.k1]
type = "spring"
a = "m1"
b = "base"
k = 32300.0
[elements.c1]
type = "damper"
a = "m1"
b = "base"
c = 514.0
[elements.k2]
type = "spring"
a = "m2"
b = "m1"
k = 50000.0
[elements.c2]
type = "damper"
a = "m2"
b = "m1"
c = 677.6
"#
    )
}
