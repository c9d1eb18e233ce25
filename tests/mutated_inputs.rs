//! User input never panics: mutated copies of the shipped URDF, robot TOML
//! and run config (numbers replaced by NaN, infinities, huge, negative or
//! non-numeric values, lines dropped or doubled, files cut short) are
//! either loaded or refused with a one-line error; a run config that loads
//! also builds its env and steps it. Mutated command lines (values replaced
//! by the same odd values, arguments dropped, doubled or swapped) are
//! parsed and run in-process, and run or are refused with a one-line
//! error. Seeded, so a failure reproduces; `PRONK_FUZZ_CASES` sets the
//! cases per target (default [`CASES`]).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use burn::tensor::Tensor;
use pronk::config::Config;
use pronk::gpu::Selected;
use pronk::model::Robot;
use pronk::rng::Rng;
use pronk::task::VecEnv;

const CASES: usize = 400;

/// Cases per target: `PRONK_FUZZ_CASES`, or [`CASES`].
fn cases() -> usize {
    std::env::var("PRONK_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES)
}

/// A refusal is one line naming what is wrong.
fn assert_one_line(what: &str, input: &str, e: &str) {
    assert!(
        !e.trim().is_empty() && !e.trim_end().contains('\n'),
        "{what}: the error is not one line for this input:\n{input}\nerror: {e}"
    );
}

const ODD_NUMBERS: [&str; 10] = [
    "NaN", "inf", "-inf", "1e30", "-1e30", "0", "-0", "1e-45", "-1", "abc",
];

/// The byte ranges of the number tokens in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut v = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'_');
        if starts {
            let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut e = i;
            while e < b.len() && (b[e].is_ascii_digit() || b"._eE+-".contains(&b[e])) {
                e += 1;
            }
            v.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    v
}

fn pick(rng: &mut Rng, n: usize) -> usize {
    (rng.next_u64() % n.max(1) as u64) as usize
}

/// One random mutation of `text`.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let nums = numbers(text);
    match pick(rng, 5) {
        0 | 1 if !nums.is_empty() => {
            let (s, e) = nums[pick(rng, nums.len())];
            let odd = ODD_NUMBERS[pick(rng, ODD_NUMBERS.len())];
            format!("{}{}{}", &text[..s], odd, &text[e..])
        }
        2 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = pick(rng, lines.len());
            lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")
        }
        3 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = pick(rng, lines.len());
            let mut out: Vec<&str> = lines.clone();
            out.insert(k, lines[k]);
            out.join("\n")
        }
        _ => {
            let mut cut = pick(rng, text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pronk_mutated_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("robots")
}

/// Run `f`, failing the test with the input if it panics.
fn no_panic<T>(what: &str, input: &str, f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(_) => panic!("{what} panicked on this input:\n{input}"),
    }
}

#[test]
fn mutated_urdfs_and_robot_tomls_load_or_are_refused() {
    let urdf = std::fs::read_to_string(robots_dir().join("a1.urdf")).unwrap();
    let toml = std::fs::read_to_string(robots_dir().join("a1.toml")).unwrap();
    let mut rng = Rng::new(5);
    let (mut loaded, mut refused) = (0, 0);
    // Cases alternate between the two targets: `cases()` of each.
    for case in 0..2 * cases() {
        let (u, t) = if case % 2 == 0 {
            (mutate(&urdf, &mut rng), toml.clone())
        } else {
            (urdf.clone(), mutate(&toml, &mut rng))
        };
        let up = scratch("a1.urdf");
        let tp = scratch("a1.toml");
        std::fs::write(&up, &u).unwrap();
        std::fs::write(&tp, &t).unwrap();
        let input = if case % 2 == 0 { &u } else { &t };
        let r = no_panic("Robot::load", input, || Robot::load(tp.to_str().unwrap()));
        match r {
            Ok(robot) => {
                loaded += 1;
                // A robot that loads stands up without a panic.
                no_panic("standing_state", input, || {
                    robot.standing_state(robot.defaults.stand.base_height)
                });
            }
            Err(e) => {
                refused += 1;
                assert_one_line("Robot::load", input, &e.to_string());
            }
        }
    }
    eprintln!("loaded {loaded}, refused {refused}");
    assert!(
        loaded > 0 && refused > 0,
        "loaded {loaded}, refused {refused}"
    );
}

#[test]
fn mutated_run_configs_load_build_and_step_or_are_refused() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/a1_flat_cpu.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let mut rng = Rng::new(9);
    let (mut built, mut refused) = (0, 0);
    for _ in 0..cases() {
        let t = mutate(&text, &mut rng);
        let p = scratch("run.toml");
        std::fs::write(&p, &t).unwrap();
        let cfg = no_panic("Config::load", &t, || Config::load(&p));
        let mut cfg = match cfg {
            Ok(c) => c,
            Err(e) => {
                assert_one_line("Config::load", &t, &e);
                refused += 1;
                continue;
            }
        };
        // Few envs, so every config that loads is also built and stepped.
        cfg.env.num_envs = 2;
        let env = no_panic("VecEnv::new", &t, || VecEnv::new(&cfg.env, &Selected::Cpu));
        let mut env = match env {
            Ok(env) => env,
            Err(e) => {
                assert_one_line("VecEnv::new", &t, &e);
                refused += 1;
                continue;
            }
        };
        no_panic("VecEnv::step", &t, || {
            let actions = Tensor::<2>::zeros([2, env.num_actions], &env.device.clone());
            env.step(actions)
        });
        built += 1;
    }
    eprintln!("built {built}, refused {refused}");
    assert!(built > 0 && refused > 0, "built {built}, refused {refused}");
}

/// Command lines whose work is small whatever their values (few envs and
/// steps; run directories and inputs that do not exist), so every mutation
/// finishes quickly: the arguments after `pronk`.
const COMMAND_LINES: [&str; 10] = [
    "info a1",
    "info --robot go2",
    "config configs/a1_flat_cpu.toml",
    "sim --robot a1 --envs 2 --seconds 0.04 --device cpu --terrain rough --target-noise 0.25 --seed 3",
    "soak --envs 2 --steps 40 --device cpu --terrain flat --check-every 5 --faults 1 --seed 2",
    "play --run /nonexistent/pronk_run --speeds 0.0,0.5 --seconds 1 --device cpu",
    "eval --run /nonexistent/pronk_run --trials 2 --seconds 1 --speeds 0.5 --device cpu",
    "eval --run /nonexistent/pronk_run --command-grid --trials 1",
    "compare --method a=/nonexistent/pronk_a --method b=/nonexistent/pronk_b",
    "export --run /nonexistent/pronk_run --checkpoint 3 --onnx /nonexistent/pronk.onnx",
];

/// One random mutation of a command line's arguments (the subcommand, the
/// first, is kept).
fn mutate_args(args: &[String], rng: &mut Rng) -> Vec<String> {
    let mut v = args.to_vec();
    let k = 1 + pick(rng, v.len() - 1).min(v.len() - 2);
    match pick(rng, 5) {
        0 | 1 => v[k] = ODD_NUMBERS[pick(rng, ODD_NUMBERS.len())].to_string(),
        2 => {
            v.remove(k);
        }
        3 => {
            let a = v[k].clone();
            v.insert(k, a);
        }
        _ => {
            let j = 1 + pick(rng, v.len() - 1);
            v.swap(k, j);
        }
    }
    v
}

#[test]
fn mutated_command_lines_run_or_are_refused() {
    use clap::Parser;
    use pronk::cli::app::{run, Cli};
    // The templates name repository files relative to the crate root.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut rng = Rng::new(13);
    let (mut ran, mut refused, mut unparsed) = (0, 0, 0);
    for case in 0..cases() {
        let template = COMMAND_LINES[case % COMMAND_LINES.len()];
        let args: Vec<String> = template
            .split(' ')
            .map(|a| {
                if a.starts_with("configs/") {
                    root.join(a).display().to_string()
                } else {
                    a.to_string()
                }
            })
            .collect();
        let args = mutate_args(&args, &mut rng);
        let line = format!("pronk {}", args.join(" "));
        let parsed = no_panic("Cli::try_parse_from", &line, || {
            Cli::try_parse_from(std::iter::once("pronk".to_string()).chain(args.clone()))
        });
        let cli = match parsed {
            Ok(cli) => cli,
            Err(e) => {
                // clap's own refusal: its first line names the argument.
                let text = e.to_string();
                let first = text.lines().next().unwrap_or("");
                assert!(!first.trim().is_empty(), "{line}: clap's error is empty");
                unparsed += 1;
                continue;
            }
        };
        match no_panic("pronk::cli::app::run", &line, || run(cli)) {
            Ok(()) => ran += 1,
            Err(e) => {
                assert_one_line("pronk::cli::app::run", &line, &e);
                refused += 1;
            }
        }
    }
    eprintln!("ran {ran}, refused {refused}, not parsed {unparsed}");
    assert!(
        ran > 0 && refused > 0 && unparsed > 0,
        "ran {ran}, refused {refused}, not parsed {unparsed}"
    );
}
