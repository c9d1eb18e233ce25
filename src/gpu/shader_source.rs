//! WGSL sources and the small `#include "file.wgsl"` preprocessor that
//! composes them: each file is pasted once, where it is first included,
//! after the layout constants generated on the Rust side.

/// Every shader file, embedded at build time: (file name, text).
pub const SHADERS: &[(&str, &str)] = &[
    ("spatial.wgsl", include_str!("../../shaders/spatial.wgsl")),
    (
        "model_access.wgsl",
        include_str!("../../shaders/model_access.wgsl"),
    ),
    (
        "heightfield.wgsl",
        include_str!("../../shaders/heightfield.wgsl"),
    ),
    (
        "kinematics.wgsl",
        include_str!("../../shaders/kinematics.wgsl"),
    ),
    ("aba.wgsl", include_str!("../../shaders/aba.wgsl")),
    ("actuator.wgsl", include_str!("../../shaders/actuator.wgsl")),
    ("contact.wgsl", include_str!("../../shaders/contact.wgsl")),
    (
        "integrate.wgsl",
        include_str!("../../shaders/integrate.wgsl"),
    ),
    ("stepper.wgsl", include_str!("../../shaders/stepper.wgsl")),
];

/// Expand `file` and its includes from `files`, after `prelude`.
pub fn compose_from(files: &[(&str, &str)], file: &str, prelude: &str) -> Result<String, String> {
    let mut out = String::from(prelude);
    let mut done: Vec<String> = Vec::new();
    let mut stack: Vec<String> = Vec::new();
    expand(files, file, &mut out, &mut done, &mut stack)?;
    Ok(out)
}

/// Expand one of the shipped [`SHADERS`].
pub fn compose(file: &str, prelude: &str) -> Result<String, String> {
    compose_from(SHADERS, file, prelude)
}

/// Bytes of one invocation's `var<private>` globals in a composed shader,
/// by WGSL's layout rules (naga's layouter: a `vec3<f32>` takes 12 bytes,
/// array strides are rounded up to the element alignment): the workspace
/// each invocation keeps, in registers or the GPU's local memory as the
/// driver's compiler decides.
pub fn private_bytes(source: &str) -> Result<u64, String> {
    use wgpu::naga;
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string(source))?;
    let mut layouter = naga::proc::Layouter::default();
    layouter
        .update(module.to_ctx())
        .map_err(|e| format!("laying out the shader's types: {e}"))?;
    Ok(module
        .global_variables
        .iter()
        .filter(|(_, g)| g.space == naga::AddressSpace::Private)
        .map(|(_, g)| layouter[g.ty].size as u64)
        .sum())
}

fn expand(
    files: &[(&str, &str)],
    file: &str,
    out: &mut String,
    done: &mut Vec<String>,
    stack: &mut Vec<String>,
) -> Result<(), String> {
    if done.iter().any(|d| d == file) {
        return Ok(());
    }
    if stack.iter().any(|d| d == file) {
        return Err(format!("include cycle: {} -> {file}", stack.join(" -> ")));
    }
    let text = files
        .iter()
        .find(|(n, _)| *n == file)
        .map(|(_, t)| *t)
        .ok_or_else(|| match stack.last() {
            Some(from) => format!("{from}: includes unknown shader '{file}'"),
            None => format!("unknown shader '{file}'"),
        })?;
    stack.push(file.to_string());
    out.push_str(&format!("// ---- {file}\n"));
    for line in text.lines() {
        match line.trim().strip_prefix("#include") {
            Some(rest) => {
                let name = rest.trim().trim_matches('"');
                expand(files, name, out, done, stack)?;
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    stack.pop();
    done.push(file.to_string());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn includes_are_pasted_once_in_dependency_order() {
        let files = [
            ("a", "A\n#include \"c\""),
            ("b", "#include \"c\"\n#include \"a\"\nB"),
            ("c", "C"),
        ];
        let s = compose_from(&files, "b", "P\n").unwrap();
        let body: Vec<&str> = s.lines().filter(|l| !l.starts_with("// ----")).collect();
        assert_eq!(body, ["P", "C", "A", "B"]);
    }

    #[test]
    fn unknown_include_and_cycles_are_errors() {
        let e = compose_from(&[("a", "#include \"zz\"")], "a", "").unwrap_err();
        assert!(e.contains("a: includes unknown shader 'zz'"), "{e}");
        let e =
            compose_from(&[("a", "#include \"b\""), ("b", "#include \"a\"")], "a", "").unwrap_err();
        assert!(e.contains("cycle"), "{e}");
    }
}
