//! User input never panics: hundreds of mutated copies of the shipped
//! URDF, robot TOML and run config (numbers replaced by NaN, infinities,
//! huge, negative or non-numeric values, lines dropped or doubled, files cut
//! short) are either loaded or refused with an error; a run config that
//! loads also builds its env and steps it. Seeded, so a failure reproduces.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use burn::tensor::Tensor;
use pronk::config::Config;
use pronk::gpu::Selected;
use pronk::model::Robot;
use pronk::rng::Rng;
use pronk::task::VecEnv;

const CASES: usize = 400;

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
    for case in 0..CASES {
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
                assert!(!e.to_string().is_empty());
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
    for _ in 0..CASES {
        let t = mutate(&text, &mut rng);
        let p = scratch("run.toml");
        std::fs::write(&p, &t).unwrap();
        let cfg = no_panic("Config::load", &t, || Config::load(&p));
        let Ok(mut cfg) = cfg else {
            refused += 1;
            continue;
        };
        // Few envs, so every config that loads is also built and stepped.
        cfg.env.num_envs = 2;
        let env = no_panic("VecEnv::new", &t, || VecEnv::new(&cfg.env, &Selected::Cpu));
        let Ok(mut env) = env else {
            refused += 1;
            continue;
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
