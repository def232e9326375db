//! `chebrdf export`: the vector files decode as docs/vectors.md says, are the same bytes for
//! the same arguments, are written atomically (a killed or failed export leaves no
//! directory), refuse to replace what is not a vector set, and the committed sample in
//! `vectors/` is what the documented command makes.

use chebrdf::device::config::{ArgMode, Config, Micro, Unit};
use chebrdf::device::design::Design;
use chebrdf::device::units::Back;
use chebrdf::rtl::export::{self, MANIFEST};
use chebrdf::runs::verify::paper;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn chebrdf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args(args)
        .output()
        .expect("the chebrdf binary runs")
}

fn export_ok(dir: &Path, args: &[&str]) {
    let mut a = vec!["export", "--out", dir.to_str().unwrap()];
    a.extend_from_slice(args);
    let o = chebrdf(&a);
    assert!(
        o.status.success(),
        "export {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(&dir.join(MANIFEST))).expect("manifest is JSON")
}

const FILES: [&str; 5] = [
    "rom.hex",
    "stim.hex",
    "expect.hex",
    "params.vh",
    "manifest.json",
];

/// The `localparam integer NAME = V;` values of params.vh.
fn param(dir: &Path, name: &str) -> i64 {
    let text = String::from_utf8(read(&dir.join("params.vh"))).unwrap();
    for line in text.lines() {
        let Some(rest) = line.strip_prefix("localparam integer ") else {
            continue;
        };
        let (n, v) = rest.split_once('=').unwrap();
        if n.trim() == name {
            return v.split(';').next().unwrap().trim().parse().unwrap();
        }
    }
    panic!("{name} not in params.vh")
}

/// Decodes one hex line by a manifest layout into field values.
fn decode(line: &str, layout: &serde_json::Value) -> Vec<(String, u64)> {
    let digits = layout["hex_digits"].as_u64().unwrap() as usize;
    assert_eq!(
        line.len(),
        digits,
        "line `{line}` has the wrong number of digits"
    );
    let bits: Vec<bool> = line
        .chars()
        .flat_map(|c| {
            let d = c.to_digit(16).expect("hex digit");
            (0..4).rev().map(move |i| (d >> i) & 1 == 1)
        })
        .collect();
    let total = bits.len();
    let width = layout["width"].as_u64().unwrap() as usize;
    assert!(
        bits[..total - width].iter().all(|b| !b),
        "padding bits set in `{line}`"
    );
    layout["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let lsb = f["lsb"].as_u64().unwrap() as usize;
            let w = f["width"].as_u64().unwrap() as usize;
            let mut v = 0u64;
            for i in 0..w {
                if bits[total - 1 - (lsb + i)] {
                    v |= 1 << i;
                }
            }
            (f["name"].as_str().unwrap().to_string(), v)
        })
        .collect()
}

fn get(fields: &[(String, u64)], name: &str) -> u64 {
    fields.iter().find(|(n, _)| n == name).unwrap().1
}

#[test]
fn same_arguments_give_identical_bytes() {
    let t = tempfile::tempdir().unwrap();
    let args = [
        "--model", "phong", "--micro", "shared", "--count", "3000", "--seed", "7",
    ];
    export_ok(&t.path().join("a"), &args);
    export_ok(&t.path().join("b"), &args);
    for f in FILES {
        assert!(
            read(&t.path().join("a").join(f)) == read(&t.path().join("b").join(f)),
            "{f} differs between two exports with the same arguments"
        );
    }
    // and another seed gives other stimuli
    export_ok(&t.path().join("c"), &["--count", "3000", "--seed", "8"]);
    assert_ne!(
        read(&t.path().join("a/stim.hex")),
        read(&t.path().join("c/stim.hex"))
    );
}

#[test]
fn files_end_with_newlines_and_match_the_manifest() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    export_ok(&dir, &["--count", "2000", "--arg", "core"]);
    let m = manifest(&dir);
    assert_eq!(m["format"], "chebrdf-vectors");
    assert_eq!(m["crate_version"], env!("CARGO_PKG_VERSION"));
    for f in FILES {
        let bytes = read(&dir.join(f));
        assert_eq!(bytes.last(), Some(&b'\n'), "{f} must end with a newline");
        if f == MANIFEST {
            continue;
        }
        let info = &m["files"][f];
        let sha: String = Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(info["sha256"], sha.as_str(), "{f}");
        assert_eq!(info["bytes"], bytes.len() as u64, "{f}");
        let lines = bytes.iter().filter(|&&b| b == b'\n').count() as u64;
        assert_eq!(info["lines"], lines, "{f}");
    }
    let cycles = param(&dir, "CYCLES") as u64;
    assert_eq!(m["counts"]["cycles"], cycles);
    assert_eq!(m["files"]["stim.hex"]["lines"], cycles);
    assert_eq!(m["files"]["expect.hex"]["lines"], cycles);
    assert_eq!(m["files"]["rom.hex"]["lines"], param(&dir, "N_MAX") as u64);
}

#[test]
fn lines_decode_to_the_documented_traffic() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    export_ok(
        &dir,
        &["--count", "3000", "--micro", "shared", "--mid-reset", "500"],
    );
    let m = manifest(&dir);
    let stim = String::from_utf8(read(&dir.join("stim.hex"))).unwrap();
    let expect = String::from_utf8(read(&dir.join("expect.hex"))).unwrap();
    let (sl, el) = (
        &m["files"]["stim.hex"]["layout"],
        &m["files"]["expect.hex"]["layout"],
    );
    let names: Vec<&str> = sl["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "rst", "ce", "in_valid", "in_exp", "in_n_x", "in_n_y", "in_n_z", "in_h_x", "in_h_y",
            "in_h_z"
        ]
    );
    let latency = m["latency"].as_u64().unwrap();
    let (mut bubbles, mut stalls, mut resets, mut outputs) = (0, 0, 0, 0);
    let mut accepted_before = false;
    for (k, (s, e)) in stim.lines().zip(expect.lines()).enumerate() {
        let s = decode(s, sl);
        let e = decode(e, el);
        let rst = get(&s, "rst") == 1;
        assert_eq!(rst, k < 2 || k == 500 || k == 501, "reset at cycle {k}");
        resets += rst as u64;
        bubbles += (get(&s, "in_valid") == 0) as u64;
        stalls += (get(&s, "ce") == 0) as u64;
        if get(&e, "out_valid") == 0 {
            assert_eq!(get(&e, "out"), 0, "out must read 0 while out_valid is low");
        } else {
            outputs += get(&s, "ce");
            assert!(k as u64 >= latency + 2);
        }
        // shared: the cycle after an accepted input, in_ready is low
        if accepted_before {
            assert_eq!(get(&e, "in_ready"), 0, "cycle {k}");
        }
        accepted_before =
            get(&s, "in_valid") == 1 && get(&s, "ce") == 1 && !rst && get(&e, "in_ready") == 1;
    }
    let c = &m["counts"];
    assert_eq!(c["reset_cycles"], resets);
    assert_eq!(c["bubble_cycles"], bubbles);
    assert_eq!(c["stall_cycles"], stalls);
    assert_eq!(c["outputs"], outputs);
    assert_eq!(m["traffic"]["mid_reset_at"], 500);
    assert!(c["flushed_by_reset"].as_u64().unwrap() > 0);
    // Every sample offered (the 3000 random ones and the directed part after them) is
    // either taken or flushed.
    let directed = m["directed"].as_u64().unwrap();
    assert!(directed > 1000, "{directed}");
    assert_eq!(c["samples"].as_u64().unwrap(), 3000 + directed);
    assert_eq!(
        c["outputs"].as_u64().unwrap() + c["flushed_by_reset"].as_u64().unwrap(),
        3000 + directed
    );
}

#[test]
fn rom_hex_holds_the_packed_words() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    export_ok(&dir, &["--count", "10", "--arg", "cosine", "--n-max", "64"]);
    let cfg = Config {
        arg: ArgMode::Cosine,
        n_max: 64,
        ..Config::default()
    };
    let d = Design::new(&cfg).unwrap();
    let m = manifest(&dir);
    let layout = &m["files"]["rom.hex"]["layout"];
    let text = String::from_utf8(read(&dir.join("rom.hex"))).unwrap();
    assert_eq!(text.lines().count(), 64);
    for (line, w) in text.lines().zip(&paper(&d).rom.words) {
        let f = decode(line, layout);
        let packed = paper(&d).rom.pack(w);
        assert_eq!(packed.len() as u64, layout["width"].as_u64().unwrap());
        assert_eq!(get(&f, "a"), paper(&d).rom.ab.to_bits(w.a));
        assert_eq!(get(&f, "b"), paper(&d).rom.ab.to_bits(w.b));
        assert_eq!(get(&f, "c"), paper(&d).rom.c.to_bits(w.c));
        assert_eq!(get(&f, "e"), w.e as u64);
        assert_eq!(get(&f, "x_cut"), w.x_cut as u64);
        // the line is Rom::pack's bit string
        let bits: String = packed.iter().map(|b| if *b { '1' } else { '0' }).collect();
        let value = u128::from_str_radix(&bits, 2).unwrap();
        assert_eq!(u128::from_str_radix(line, 16).unwrap(), value);
    }
    assert_eq!(param(&dir, "REFLECTED"), 1);
    assert_eq!(param(&dir, "C_SIGNED"), paper(&d).fmt.c.signed as i64);
    assert_eq!(param(&dir, "ROM_W"), paper(&d).rom.word_bits() as i64);
}

#[test]
fn library_export_reports_the_pipeline() {
    let t = tempfile::tempdir().unwrap();
    let cfg = Config {
        micro: Micro::Shared,
        ..Config::default()
    };
    let d = Design::new(&cfg).unwrap();
    let opts = export::Options {
        samples: chebrdf::inputs::source::SampleSource::Generated {
            workload: chebrdf::inputs::workload::Workload::Random,
            count: 500,
            seed: 3,
        },
        seed: 3,
        mid_reset: export::MidReset::Off,
        source: "random".into(),
        vcd: Some(t.path().join("model.vcd")),
        force: false,
        directed: false,
    };
    let s = export::export(&d, &opts, &t.path().join("v")).unwrap();
    assert_eq!(s.latency, 5);
    assert_eq!(s.interval, 2);
    assert_eq!(s.mid_reset_at, None);
    assert_eq!(s.counts.samples, 500);
    assert_eq!(s.counts.outputs, 500);
    assert_eq!(s.counts.reset_cycles, 2);
    let vcd = String::from_utf8(read(&t.path().join("model.vcd"))).unwrap();
    let names: Vec<&str> = vcd
        .lines()
        .filter(|l| l.starts_with("$var"))
        .filter_map(|l| l.split_whitespace().nth(4))
        .collect();
    for (name, _) in chebrdf::models::cycle::signals(&d) {
        assert!(
            names.contains(&name.as_str()),
            "{name} missing from the VCD"
        );
    }
    // one sample per cycle: timestamps 0, 5, ..., 10 cycles
    assert!(vcd.contains(&format!("#{}\n", 10 * s.counts.cycles)));
}

#[test]
fn existing_directories_are_refused_unless_a_vector_set_and_forced() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    let dir_s = dir.to_str().unwrap();

    // Not a vector set: refused, with or without --force, and left alone.
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), b"mine").unwrap();
    for force in [false, true] {
        let mut a = vec!["export", "--out", dir_s, "--count", "10"];
        if force {
            a.push("--force");
        }
        let o = chebrdf(&a);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.starts_with("error:") && err.contains("not a chebrdf vector set"),
            "{err}"
        );
        assert_eq!(read(&dir.join("notes.txt")), b"mine");
    }
    std::fs::remove_dir_all(&dir).unwrap();

    // A file in the way.
    std::fs::write(&dir, b"x").unwrap();
    assert!(
        !chebrdf(&["export", "--out", dir_s, "--count", "10"])
            .status
            .success()
    );
    std::fs::remove_file(&dir).unwrap();

    // An empty directory is as good as none.
    std::fs::create_dir(&dir).unwrap();
    export_ok(&dir, &["--count", "10", "--seed", "1"]);
    let first = read(&dir.join("stim.hex"));

    // A vector set: refused without --force, replaced with it.
    let o = chebrdf(&["export", "--out", dir_s, "--count", "10", "--seed", "2"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(read(&dir.join("stim.hex")), first);
    export_ok(&dir, &["--count", "10", "--seed", "2", "--force"]);
    assert_ne!(read(&dir.join("stim.hex")), first);
    assert_eq!(manifest(&dir)["seed"], 2);
    assert_no_leftovers(t.path(), "v");
}

/// No `.NAME.partial-*` staging directory is left in `parent`.
fn assert_no_leftovers(parent: &Path, name: &str) {
    let left: Vec<PathBuf> = std::fs::read_dir(parent)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(&format!(".{name}.partial-"))
        })
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn a_failed_export_leaves_nothing() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    // The waveform's directory does not exist: the export fails after staging began.
    let o = chebrdf(&[
        "export",
        "--out",
        dir.to_str().unwrap(),
        "--count",
        "100",
        "--vcd",
        t.path().join("no/such/dir/w.vcd").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(!dir.exists());
    assert_no_leftovers(t.path(), "v");
}

#[test]
fn a_killed_export_leaves_no_directory() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    let mut child = Command::new(env!("CARGO_BIN_EXE_chebrdf"))
        .args([
            "export",
            "--out",
            dir.to_str().unwrap(),
            "--count",
            "100000000",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the staging directory has data in it, then kill the process part-way.
    let start = Instant::now();
    loop {
        let staged: Vec<PathBuf> = std::fs::read_dir(t.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with(".v.partial-")
            })
            .collect();
        let busy = staged
            .iter()
            .any(|p| std::fs::metadata(p.join("stim.hex")).is_ok_and(|m| m.len() > 1 << 20));
        if busy {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the export never started writing"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the export ended early"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!dir.exists(), "a killed export left {}", dir.display());
}

#[test]
fn the_committed_sample_is_a_fresh_export() {
    // The command docs/vectors.md gives for regenerating vectors/.
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("vectors");
    export_ok(&dir, &["--count", "200"]);
    for f in FILES {
        assert!(
            read(&dir.join(f)) == read(&repo.join("vectors").join(f)),
            "vectors/{f} is stale: regenerate it with `cargo run --release -- export --out vectors --count 200 --force`"
        );
    }
}

/// An explog set: the two segment tables instead of rom.hex, each word decoding (by the
/// manifest's layout) to the design's table, the explog parameters after the paper unit's,
/// and the manifest's `explog` key; the same arguments give the same bytes.
#[test]
fn explog_sets_hold_the_segment_tables() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("v");
    let args = [
        "--unit",
        "explog",
        "--model",
        "phong",
        "--log-segments",
        "8",
    ];
    let mut a = args.to_vec();
    a.extend_from_slice(&["--count", "50"]);
    export_ok(&dir, &a);
    assert!(!dir.join("rom.hex").exists());
    let m = manifest(&dir);
    assert_eq!(m["explog"]["widths"]["log_segments"], 8);
    assert_eq!(m["explog"]["i_max"], 9);
    let cfg = Config {
        unit: chebrdf::device::config::Unit::Explog,
        model: chebrdf::device::config::FrontEnd::Phong,
        log_segments: Some(8),
        ..Config::default()
    };
    let d = Design::new(&cfg).unwrap();
    let xl = d.back.explog().expect("an explog design");
    for (file, table, pre) in [
        ("log_rom.hex", &xl.log.table, "LOG"),
        ("exp_rom.hex", &xl.exp.table, "EXP"),
    ] {
        let info = &m["files"][file];
        let layout = &info["layout"];
        let text = String::from_utf8(read(&dir.join(file))).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), table.words.len(), "{file}");
        assert_eq!(param(&dir, &format!("{pre}_SEGMENTS")), lines.len() as i64);
        assert_eq!(
            param(&dir, &format!("{pre}_ROM_W")),
            layout["width"].as_i64().unwrap()
        );
        assert_eq!(info["lines"], lines.len() as u64);
        for (line, w) in lines.iter().zip(&table.words) {
            let f = decode(line, layout);
            for (k, name) in ["a", "b", "c"].iter().enumerate() {
                let width = layout["fields"][k]["width"].as_u64().unwrap() as u32;
                let v = get(&f, name) as i64;
                // Sign-extend the field's two's complement code.
                let v = (v << (64 - width)) >> (64 - width);
                assert_eq!(v, w[k], "{file} {name}");
            }
        }
    }
    let params = String::from_utf8(read(&dir.join("params.vh"))).unwrap();
    assert!(params.contains("`define CHEBRDF_EXPLOG"));
    // The set names only what the explog unit has (issue 23, points 4 and 7): none of the
    // paper unit's modes, argument, angle, ROM or Horner names, formats or points.
    let names: Vec<&str> = params
        .lines()
        .filter_map(|l| l.strip_prefix("localparam integer "))
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    for paper in [
        "ARG",
        "ARG_ANGLE",
        "MICRO",
        "MICRO_SHARED",
        "W_U",
        "W_S",
        "W_K",
        "W_Q",
        "W_XS",
        "W_AB",
        "W_C",
        "W_E",
        "W_T",
        "W_Y",
        "F_AB",
        "C_SIGNED",
        "REFLECTED",
        "R_SQRT",
        "R_POLY",
        "R_X",
        "R_T",
        "K1",
        "K2",
        "ROM_W",
        "ROM_DIGITS",
    ] {
        assert!(!names.contains(&paper), "{paper} in an explog params.vh");
    }
    for shared in [
        "W_IN",
        "W_D",
        "W_X",
        "F_X",
        "W_OUT",
        "R_DOT",
        "R_REFLECT",
        "R_OUT",
        "OVF",
    ] {
        assert!(names.contains(&shared), "{shared} missing");
    }
    let head = params.lines().nth(2).unwrap();
    assert!(
        head.contains("unit=explog") && !head.contains("w_coef"),
        "{head}"
    );
    let m_obj = m.as_object().unwrap();
    for paper in ["formats", "angle", "rom_reflected"] {
        assert!(!m_obj.contains_key(paper), "manifest key {paper}");
    }
    assert!(m["widths"].get("w_coef").is_none());
    assert!(m["explog"]["formats"]["vin"]["frac_bits"].as_u64() == Some(22));
    let config = m["config"].as_object().unwrap();
    for paper in ["arg", "coef", "micro", "w_x", "w_coef", "tol"] {
        assert!(!config.contains_key(paper), "config key {paper}");
    }
    // The explog widths and points are listed even where they took their defaults.
    assert_eq!(m["config"]["log_segments"], 8);
    assert_eq!(m["config"]["p_frac"], 15);
    // The points in the unit's datapath order, as the file has them (the parsed JSON
    // object sorts its keys).
    let text = String::from_utf8(read(&dir.join(MANIFEST))).unwrap();
    let at = text.find("\"rounding\": {").unwrap();
    let block = &text[at..at + text[at..].find('}').unwrap()];
    let points: Vec<&str> = block.split('"').skip(3).step_by(4).collect();
    assert_eq!(points, ["dot", "reflect", "log", "p", "exp", "out"]);
    assert_eq!(param(&dir, "LOG_SEG_BITS"), 3);
    assert_eq!(param(&dir, "W_L"), xl.fmt.l.width() as i64);
    assert_eq!(param(&dir, "LATENCY"), 9);
    let again = t.path().join("again");
    export_ok(&again, &a);
    for f in [
        "log_rom.hex",
        "exp_rom.hex",
        "stim.hex",
        "expect.hex",
        "params.vh",
        MANIFEST,
    ] {
        assert_eq!(read(&dir.join(f)), read(&again.join(f)), "{f}");
    }
}

/// The configurations the fast-writer tests run: both units, both front ends, every
/// argument mode, both micro-architectures, odd widths.
fn writer_configs() -> Vec<Config> {
    use chebrdf::device::config::{FrontEnd, Unit};
    let c = Config::default;
    vec![
        c(),
        Config {
            model: FrontEnd::Phong,
            micro: Micro::Shared,
            ..c()
        },
        Config {
            arg: ArgMode::Cosine,
            w_in: Some(26),
            w_x: Some(25),
            ..c()
        },
        Config {
            arg: ArgMode::Core,
            n_max: 70,
            w_out: 11,
            ..c()
        },
        Config {
            unit: Unit::Explog,
            ..c()
        },
        Config {
            unit: Unit::Explog,
            model: FrontEnd::Phong,
            log_segments: Some(8),
            ..c()
        },
    ]
}

/// `Layout::push_hex` (the word packed in limbs) writes the bytes of the original bit-by-bit
/// formatter, `push_hex_bitwise`, on random words (all 64 bits random, so that truncation to
/// each field's width is exercised) of every layout of the vector files of both units, and of
/// random layouts up to past the limb path's limit.
#[test]
fn the_fast_hex_writer_writes_the_old_formatting() {
    use chebrdf::hw::fixed_point::Format;
    use rand::{Rng, SeedableRng};
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(13);
    let mut layouts = Vec::new();
    for cfg in writer_configs() {
        let d = Design::new(&cfg).unwrap();
        layouts.push(export::stim_layout(&d));
        layouts.push(export::expect_layout(&d));
        match &d.back {
            Back::Explog(x) => {
                layouts.push(export::seg_layout(&x.log.table.layout));
                layouts.push(export::seg_layout(&x.exp.table.layout));
            }
            Back::Paper(p) => layouts.push(export::rom_layout(&p.rom)),
        }
    }
    for _ in 0..200 {
        let fields: Vec<(String, Format)> = (0..1 + rng.next_u64() % 20)
            .map(|i| {
                let w = 1 + (rng.next_u64() % 64) as u32;
                let f = if rng.next_u64() & 1 == 1 {
                    Format::signed(w - 1, 0)
                } else {
                    Format::unsigned(w, 0)
                };
                (format!("f{i}"), f)
            })
            .collect();
        let refs: Vec<(&str, Format)> = fields.iter().map(|(n, f)| (n.as_str(), *f)).collect();
        layouts.push(export::Layout::new(&refs));
    }
    assert!(
        layouts
            .iter()
            .any(|l| l.hex_digits as usize > export::WORD_LIMBS * 16),
        "some layout takes the bit-by-bit path"
    );
    for l in &layouts {
        let (mut fast, mut slow) = (Vec::new(), Vec::new());
        for _ in 0..300 {
            let mut v: Vec<u64> = l.fields.iter().map(|_| rng.next_u64()).collect();
            // Some all-zero and all-one words, the edges of every field.
            match rng.next_u64() % 8 {
                0 => v.iter_mut().for_each(|x| *x = 0),
                1 => v.iter_mut().for_each(|x| *x = !0),
                _ => {}
            }
            l.push_hex(&v, &mut fast);
            l.push_hex_bitwise(&v, &mut slow);
        }
        assert_eq!(
            String::from_utf8(fast).unwrap(),
            String::from_utf8(slow).unwrap(),
            "{l:?}"
        );
    }
}

/// The export's fast path (FastPipe fed by the fast bit-true model, taken without `--vcd`)
/// writes the same files as its reference path (the stage-by-stage pipeline and
/// `Design::eval`, taken with `--vcd`), on the configurations of both units, with and without
/// the mid-run reset.
#[test]
fn the_fast_export_path_writes_the_reference_paths_bytes() {
    let t = tempfile::tempdir().unwrap();
    for (i, cfg) in writer_configs().into_iter().enumerate() {
        let d = Design::new(&cfg).unwrap();
        for (j, mid_reset) in [export::MidReset::Auto, export::MidReset::At(37)]
            .into_iter()
            .enumerate()
        {
            let opts = |vcd: Option<PathBuf>| export::Options {
                samples: chebrdf::inputs::source::SampleSource::Generated {
                    workload: chebrdf::inputs::workload::Workload::Random,
                    count: 3000,
                    seed: 5 + i as u64,
                },
                seed: 11 + j as u64,
                mid_reset,
                source: "random".into(),
                vcd,
                force: false,
                directed: false,
            };
            let fast = t.path().join(format!("fast{i}_{j}"));
            let reference = t.path().join(format!("ref{i}_{j}"));
            let a = export::export(&d, &opts(None), &fast).unwrap();
            let vcd = t.path().join(format!("w{i}_{j}.vcd"));
            let b = export::export(&d, &opts(Some(vcd)), &reference).unwrap();
            assert_eq!(a.counts, b.counts, "config {i}");
            let mut names: Vec<String> = std::fs::read_dir(&reference)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            assert!(names.contains(&"stim.hex".to_string()), "{names:?}");
            for f in &names {
                assert!(
                    read(&fast.join(f)) == read(&reference.join(f)),
                    "config {i}, mid-run reset {mid_reset:?}: {f} differs between the fast and the reference path"
                );
            }
        }
    }
}

/// The typed `Manifest` reads every manifest `export` writes (both units, an exponent set, a
/// pipelined set, and the committed sample) and writes it again to the same bytes; what it
/// reads is the design's (unit, latency, cuts), and a manifest of another format, version or
/// with a key it does not know is refused with the reason.
#[test]
fn the_manifest_reads_back_as_written() {
    use chebrdf::rtl::export::Manifest;
    let t = tempfile::tempdir().unwrap();
    let mut cfgs = writer_configs();
    cfgs.push(Config {
        n_set: Some(vec![8, 32, 128]),
        ..Config::default()
    });
    cfgs.push(Config {
        target_mhz: Some(40.0),
        ..Config::default()
    });
    let mut dirs = vec![PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("vectors")];
    for (i, cfg) in cfgs.iter().enumerate() {
        let d = Design::new(cfg).unwrap();
        let dir = t.path().join(format!("m{i}"));
        let opts = export::Options {
            samples: chebrdf::inputs::source::SampleSource::Generated {
                workload: chebrdf::inputs::workload::Workload::Random,
                count: 200,
                seed: 3,
            },
            seed: 3,
            mid_reset: export::MidReset::Auto,
            source: "random".into(),
            vcd: None,
            force: false,
            directed: false,
        };
        export::export(&d, &opts, &dir).unwrap();
        let m = Manifest::read(&dir).unwrap();
        assert_eq!(m.unit(), cfg.unit, "config {i}");
        // An explog set lists its widths after defaults: the same configuration, given.
        let mut given = cfg.clone();
        if cfg.unit == Unit::Explog {
            let e = cfg.explog_widths();
            given.log_segments = Some(e.log_segments);
            given.log_frac = Some(e.log_frac);
            given.p_frac = Some(e.p_frac);
            given.exp_segments = Some(e.exp_segments);
            given.exp_frac = Some(e.exp_frac);
        }
        assert_eq!(m.config, given, "config {i}");
        assert_eq!(m.formats.is_some(), cfg.unit == Unit::Paper, "config {i}");
        assert_eq!(m.latency, d.latency(), "config {i}");
        assert_eq!(m.cuts.is_some(), cfg.target_mhz.is_some(), "config {i}");
        assert_eq!(
            m.n_set.map(|s| s.iter().map(|e| e.n).collect::<Vec<_>>()),
            cfg.n_set,
            "config {i}"
        );
        dirs.push(dir);
    }
    for dir in &dirs {
        let bytes = read(&dir.join(MANIFEST));
        let m = Manifest::from_json(std::str::from_utf8(&bytes).unwrap()).unwrap();
        assert!(
            m.to_json() == bytes,
            "{}: the manifest read back does not write the same bytes",
            dir.display()
        );
    }
    let text = String::from_utf8(read(&dirs[0].join(MANIFEST))).unwrap();
    for (bad, why) in [
        (
            text.replacen("chebrdf-vectors", "other", 1),
            "is not `chebrdf-vectors`",
        ),
        (
            text.replacen("\"format_version\": 1", "\"format_version\": 9", 1),
            "format version 9",
        ),
        (
            text.replacen("\"seed\": 1,", "\"seed\": 1, \"extra\": 0,", 1),
            "unknown field `extra`",
        ),
    ] {
        let e = Manifest::from_json(&bad).unwrap_err();
        assert!(e.contains(why), "{e}");
    }
}

/// The `parameter integer NAME = V` defaults in the `#( ... )` header of `module` in `file`.
fn rtl_defaults(file: &str, module: &str) -> Vec<(String, i64)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("rtl_model")
        .join(file);
    let text = String::from_utf8(read(&path)).unwrap();
    let start = text
        .find(&format!("module {module} #("))
        .unwrap_or_else(|| panic!("no module {module} in {file}"));
    let mut out = Vec::new();
    for line in text[start..].lines().skip(1) {
        let l = line.trim();
        if l.starts_with(')') {
            break;
        }
        let Some(rest) = l.strip_prefix("parameter integer ") else {
            continue;
        };
        let (name, v) = rest.split_once('=').unwrap();
        // A default written as an expression (`N_WORDS = N_MAX`) follows the one it names.
        if let Ok(v) = v.trim().split([',', ' ']).next().unwrap().parse() {
            out.push((name.trim().to_string(), v));
        }
    }
    assert!(out.len() > 20, "{file}: {} parameters read", out.len());
    out
}

/// A user who instantiates `brdf_unit` or `brdf_explog` without parameters gets the default
/// configuration of that unit: every default in the module's header that params.vh names
/// is the value `chebrdf export` (no flags but `--unit`) writes there.
#[test]
fn the_rtl_tops_default_to_the_default_configurations() {
    let t = tempfile::tempdir().unwrap();
    for (unit, file, module) in [
        ("paper", "brdf_unit.v", "brdf_unit"),
        ("explog", "brdf_explog.v", "brdf_explog"),
    ] {
        let dir = t.path().join(unit);
        export_ok(&dir, &["--unit", unit, "--count", "10"]);
        let mut named = 0;
        for (name, v) in rtl_defaults(file, module) {
            let text = String::from_utf8(read(&dir.join("params.vh"))).unwrap();
            if !text.contains(&format!("localparam integer {name} ")) {
                continue;
            }
            named += 1;
            assert_eq!(v, param(&dir, &name), "{module}: default of {name}");
        }
        assert!(named > 20, "{module}: {named} defaults compared");
    }
}

/// Every `parameter` name in the `#( ... )` header of `module` in `file`.
fn rtl_parameter_names(file: &str, module: &str) -> Vec<String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("rtl_model")
        .join(file);
    let text = String::from_utf8(read(&path)).unwrap();
    let start = text.find(&format!("module {module} #(")).unwrap();
    let mut out = Vec::new();
    for line in text[start..].lines().skip(1) {
        let l = line.trim();
        if l.starts_with(')') {
            break;
        }
        let Some(rest) = l.strip_prefix("parameter ") else {
            continue;
        };
        let before_eq = rest.split('=').next().unwrap();
        out.push(before_eq.split_whitespace().last().unwrap().to_string());
    }
    out
}

/// docs/vectors.md's lists "Which names are parameters of `brdf_unit`" and "... of
/// `brdf_explog`" name exactly the parameters of each RTL top (the cuts' `CUT_*`/`DEPTH_*`,
/// the `*_FILE` paths and an exponent set's `N_WORDS`/`N_BASE` are documented apart).
#[test]
fn the_documented_parameter_lists_are_the_rtl_tops() {
    let docs = String::from_utf8(read(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/vectors.md"),
    ))
    .unwrap();
    for (file, module) in [
        ("brdf_unit.v", "brdf_unit"),
        ("brdf_explog.v", "brdf_explog"),
    ] {
        let head = format!("Which names are **parameters of `{module}`**:");
        let at = docs
            .find(&head)
            .unwrap_or_else(|| panic!("docs/vectors.md: no list for {module}"));
        let list = &docs[at + head.len()..];
        let list = &list[..list.find("(and").unwrap()];
        let mut documented: Vec<String> = list
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect();
        let mut rtl: Vec<String> = rtl_parameter_names(file, module)
            .into_iter()
            .filter(|n| {
                !n.starts_with("CUT_")
                    && !n.starts_with("DEPTH_")
                    && !n.ends_with("_FILE")
                    && n != "N_WORDS"
                    && n != "N_BASE"
                    && n != "DOT_FORM"
            })
            .collect();
        documented.sort();
        rtl.sort();
        assert_eq!(documented, rtl, "{module}");
    }
}
