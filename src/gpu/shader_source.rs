//! WGSL sources and the small preprocessor that composes them, after the
//! layout constants generated on the Rust side:
//! - `#include "file.wgsl"`: each file is pasted once, where it is first
//!   included;
//! - `#unroll i in A..B` … `#end`: the lines between, once for each `i`
//!   from `A` to `B − 1`, each copy in braces of its own, with `$i` written
//!   as the value (`3u`). `A` and `B` are sums and differences of integers and the
//!   prelude's `u32` constants (`0..NB`, `$j + 1..6`). A loop whose bounds
//!   are layout constants becomes straight-line code whose every index is
//!   static, so that a driver can keep the arrays it indexes in registers
//!   instead of per-invocation memory.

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
    let consts = prelude_constants(prelude);
    let mut ctx = Expansion {
        files,
        consts: &consts,
        out: &mut out,
        done: &mut done,
        stack: &mut stack,
    };
    ctx.expand(file)?;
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

/// The `u32` constants `prelude` declares (`const NAME: u32 = 12u;`).
fn prelude_constants(prelude: &str) -> Vec<(String, u64)> {
    prelude
        .lines()
        .filter_map(|l| {
            let (name, value) = l.trim().strip_prefix("const ")?.split_once(": u32 = ")?;
            let value = value.trim().strip_suffix(';')?.trim().strip_suffix('u')?;
            Some((name.trim().to_string(), value.parse().ok()?))
        })
        .collect()
}

/// The value of an unroll bound: integers (`3`, `3u`) and constant names
/// joined by `+` and `-`.
fn bound(expr: &str, consts: &[(String, u64)]) -> Result<u64, String> {
    let mut total: i64 = 0;
    let mut sign = 1;
    let spaced = expr.replace('+', " + ").replace('-', " - ");
    for term in spaced.split_whitespace() {
        match term {
            "+" => sign = 1,
            "-" => sign = -1,
            t => {
                let digits = t.strip_suffix('u').unwrap_or(t);
                let v = match digits.parse::<u64>() {
                    Ok(v) => v,
                    Err(_) => consts
                        .iter()
                        .find(|(n, _)| n == t)
                        .map(|(_, v)| *v)
                        .ok_or_else(|| format!("unknown constant `{t}` in the bound `{expr}`"))?,
                };
                total += sign * v as i64;
            }
        }
    }
    u64::try_from(total).map_err(|_| format!("the bound `{expr}` is negative"))
}

/// `text` with `$var` written as `{value}u` (not inside a longer `$name`).
fn substitute(text: &str, var: &str, value: u64) -> String {
    let pattern = format!("${var}");
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find(&pattern) {
        let after = &rest[at + pattern.len()..];
        out.push_str(&rest[..at]);
        if after.starts_with(ident) {
            // `$ij` is another variable.
            out.push_str(&pattern);
        } else {
            out.push_str(&format!("{value}u"));
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

/// `text` with every `#unroll` block expanded (nested ones too).
fn unroll(text: &str, consts: &[(String, u64)]) -> Result<String, String> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        let trimmed = line.trim();
        if trimmed == "#end" {
            return Err(format!("line {}: `#end` without `#unroll`", i + 1));
        }
        let Some(header) = trimmed.strip_prefix("#unroll") else {
            out.push_str(line);
            out.push('\n');
            i += 1;
            continue;
        };
        let malformed = || {
            format!(
                "line {}: `{trimmed}`: expected `#unroll VAR in A..B`",
                i + 1
            )
        };
        let (var, range) = header.trim().split_once(" in ").ok_or_else(malformed)?;
        let (from, to) = range.split_once("..").ok_or_else(malformed)?;
        let var = var.trim();
        if var.is_empty() || !var.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(malformed());
        }
        let (from, to) = (
            bound(from, consts).map_err(|e| format!("line {}: {e}", i + 1))?,
            bound(to, consts).map_err(|e| format!("line {}: {e}", i + 1))?,
        );
        let mut depth = 1;
        let mut end = i + 1;
        while end < lines.len() {
            let t = lines[end].trim();
            if t.starts_with("#unroll") {
                depth += 1;
            } else if t == "#end" {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            end += 1;
        }
        if depth > 0 {
            return Err(format!("line {}: `#unroll` without `#end`", i + 1));
        }
        let body = lines[i + 1..end].join("\n");
        for k in from..to {
            let copy = unroll(&substitute(&body, var, k), consts)
                .map_err(|e| format!("in the `#unroll` of line {}: {e}", i + 1))?;
            out.push_str("{\n");
            out.push_str(&copy);
            out.push_str("}\n");
        }
        i = end + 1;
    }
    Ok(out)
}

/// The state of one composition: the files, the prelude's constants, the
/// text so far, the files pasted and the include chain.
struct Expansion<'a> {
    files: &'a [(&'a str, &'a str)],
    consts: &'a [(String, u64)],
    out: &'a mut String,
    done: &'a mut Vec<String>,
    stack: &'a mut Vec<String>,
}

impl Expansion<'_> {
    fn expand(&mut self, file: &str) -> Result<(), String> {
        if self.done.iter().any(|d| d == file) {
            return Ok(());
        }
        if self.stack.iter().any(|d| d == file) {
            return Err(format!(
                "include cycle: {} -> {file}",
                self.stack.join(" -> ")
            ));
        }
        let text = self
            .files
            .iter()
            .find(|(n, _)| *n == file)
            .map(|(_, t)| *t)
            .ok_or_else(|| match self.stack.last() {
                Some(from) => format!("{from}: includes unknown shader '{file}'"),
                None => format!("unknown shader '{file}'"),
            })?;
        let text = unroll(text, self.consts).map_err(|e| format!("{file}: {e}"))?;
        self.stack.push(file.to_string());
        self.out.push_str(&format!("// ---- {file}\n"));
        for line in text.lines() {
            match line.trim().strip_prefix("#include") {
                Some(rest) => {
                    let name = rest.trim().trim_matches('"');
                    self.expand(name)?;
                }
                None => {
                    self.out.push_str(line);
                    self.out.push('\n');
                }
            }
        }
        self.stack.pop();
        self.done.push(file.to_string());
        Ok(())
    }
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

    fn body_of(s: &str) -> Vec<&str> {
        s.lines()
            .filter(|l| !l.starts_with("// ----") && !l.starts_with("const "))
            .map(str::trim)
            .collect()
    }

    #[test]
    fn unroll_writes_each_value_into_its_own_block() {
        let files = [(
            "a",
            "x\n#unroll i in 1..N\n  w[$i] = w[P[$i]] + $i;\n#end\ny",
        )];
        let s = compose_from(&files, "a", "const N: u32 = 3u;\n").unwrap();
        assert_eq!(
            body_of(&s),
            [
                "x",
                "{",
                "w[1u] = w[P[1u]] + 1u;",
                "}",
                "{",
                "w[2u] = w[P[2u]] + 2u;",
                "}",
                "y"
            ]
        );
    }

    #[test]
    fn unroll_nests_and_its_bounds_may_use_the_outer_value() {
        let files = [(
            "a",
            "#unroll j in 0..3\n#unroll k in $j + 1..N - 1\nf($j, $k, $jk);\n#end\n#end",
        )];
        let s = compose_from(&files, "a", "const N: u32 = 4u;\n").unwrap();
        let calls: Vec<&str> = body_of(&s)
            .into_iter()
            .filter(|l| l.starts_with('f'))
            .collect();
        assert_eq!(
            calls,
            ["f(0u, 1u, $jk);", "f(0u, 2u, $jk);", "f(1u, 2u, $jk);"]
        );
        // An empty range writes nothing.
        let s = compose_from(&[("a", "#unroll i in 2..2\nz\n#end")], "a", "").unwrap();
        assert!(!s.contains('z'), "{s}");
    }

    #[test]
    fn malformed_unrolls_are_errors_naming_file_and_line() {
        for (text, want) in [
            (
                "a\n#unroll i in 0..M\nb\n#end",
                "a: line 2: unknown constant `M`",
            ),
            (
                "#unroll i in 0..2\nb",
                "a: line 1: `#unroll` without `#end`",
            ),
            ("b\n#end", "a: line 2: `#end` without `#unroll`"),
            ("#unroll i 0..2\nb\n#end", "expected `#unroll VAR in A..B`"),
            (
                "#unroll i in 2 - 3..2\nb\n#end",
                "the bound `2 - 3` is negative",
            ),
        ] {
            let e = compose_from(&[("a", text)], "a", "").unwrap_err();
            assert!(e.contains(want), "{text:?}: {e}");
        }
    }
}
