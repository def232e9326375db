//! The range walk: which bits of the unit's datapath can toggle at all under a set's
//! configuration, found by running the reference RTL itself over every input its back end
//! can see (Verilator, toggle coverage), so that `cosim --coverage --ranges` counts a bit
//! that no input can move (the high bits of a rounding sum that never reaches them) as
//! constant, with a proof, rather than as a hole in the set.
//!
//! ```text
//!   walk A: every d code D (all 2^W_D) --inputs N = (1, 2^-F_IN, 0), H = (D >> k, D mod 2^k << s, 0),
//!           checked: the bit-true model's d is D--> the unit, in_exp cycling over every code
//!   walk B: paper: one D per distinct key (x, back) x every in_exp code;
//!           explog: one (D, code) per distinct (p, bad, back) that mul_n makes of a key (l, back)
//!   the first sample once more                     --> coverage.dat of the walk
//!   a back-end bit counted at most once in the walk = constant for every token (the power-up
//!   value aside); the front end's bits (dut.u_front.*) and the input ports are not claimed
//! ```
//!
//! Why that is a proof. Every datapath signal of the unit is a function of one token's
//! values in one (sub-)stage, or of the power-up zeros: registers load a token's values or
//! hold them (bubbles, `ce` low; a reset clears only valid bits), and no block mixes two
//! tokens. A token's values are functions of its `d` and its `in_exp` code: the argument
//! stages (angle root and angle x, or log2) of `d` alone, which walk A gives every value
//! of; the Horner steps of the key and the code, which walk B gives every pair of; explog's
//! exp2 and output stage of mul_n's result and back, which walk B gives every value of
//! (mul_n itself sees pairs (l, n) that are not all walked: its bits are not claimed). Every `d` code is reached (each sample is
//! checked against the model), so the walk sees every value every signal can take, and a
//! bit that changes at most once in it (the step from the simulator's initial 0 to its
//! value) takes one value for every token. A bit that takes both values changes at least
//! twice: the walk ends with its first sample again, so a bit that changed once returns.
//! The key is what the next stage reads from the argument stage (brdf_unit.v's `ag_x`,
//! `ag_back`; brdf_explog.v's `log_l_l`, `log_l_back`): the mapping from the model's token to
//! those registers is written out in [`key`] and checked by the walk's own outputs (each
//! walk's samples are counted by the harness) and by the set runs (a bit called constant
//! that toggles in a set run is listed as a contradiction, `coverage::with_constants`).
//! Blinn sets of the product dot form only (the input construction); others are refused.

use crate::device::config::{DotForm, FrontEnd, Unit};
use crate::device::datapath::{Input, flag};
use crate::device::design::Design;
use crate::device::units::Back;
use crate::rtl::cosim::{self, CosimError, Simulator};
use crate::rtl::coverage::{self, ModuleCoverage, WalkFigures};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// The walk's harness: the unit driven from records on stdin (`in_exp`, N, H: seven 32-bit
/// words a sample), `in_valid` while records last, `ce` low one cycle in eight, a reset at
/// the start and at the end (never while a token is in flight); then the counts.
const WALK_CPP: &str = r#"// The range walk's main (chebrdf cosim --coverage --ranges): one sample a record of
// seven little-endian 32-bit words on stdin (in_exp, n_x, n_y, n_z, h_x, h_y, h_z), offered
// until taken (reset in the first and last two cycles, ce low one cycle in eight); then 64
// idle cycles and the coverage counts written to coverage.dat.
#include "verilated.h"
#include "verilated_cov.h"
#include "Vtb_brdf.h"
#include <cstdint>
#include <cstdio>
#include <memory>
int main(int argc, char** argv) {
    const std::unique_ptr<VerilatedContext> contextp{new VerilatedContext};
    contextp->commandArgs(argc, argv);
    const std::unique_ptr<Vtb_brdf> top{new Vtb_brdf{contextp.get()}};
    uint32_t r[7] = {0, 0, 0, 0, 0, 0, 0};
    bool have = fread(r, sizeof r, 1, stdin) == 1;
    unsigned long long taken = 0;
    int idle = 0;
    top->rst = 1;
    top->ce = 1;
    top->clk = 0;
    top->eval();
    unsigned long long cycle = 0;
    while (idle < 64) {
        // Reset in the first two cycles and the last two, ce low one cycle in eight: the
        // control bits move (the walk's claims are about the data; control is not walked).
        top->rst = cycle < 2 || idle >= 62;
        top->ce = (cycle % 8) != 7;
        cycle++;
        top->in_valid = have && !top->rst;
        top->in_exp = r[0];
        top->in_n_x = r[1]; top->in_n_y = r[2]; top->in_n_z = r[3];
        top->in_h_x = r[4]; top->in_h_y = r[5]; top->in_h_z = r[6];
        top->clk = 0;
        top->eval();
        contextp->timeInc(5);
        // Taken on an enabled edge out of reset (brdf_unit.v: take = in_valid && in_ready).
        const bool take = have && top->in_ready && top->ce && !top->rst;
        top->clk = 1;
        top->eval();
        contextp->timeInc(5);
        if (take) {
            taken++;
            have = fread(r, sizeof r, 1, stdin) == 1;
        }
        if (!have) idle++;
    }
    top->final();
    contextp->coveragep()->write("coverage.dat");
    printf("WALK taken=%llu\n", taken);
    return 0;
}
"#;

/// What the walk found.
#[derive(Clone, Debug)]
pub struct Walk {
    pub figures: WalkFigures,
    /// The constant bits, named as the coverage report names them (`dut.u_q.rnd[20]`),
    /// with their value for every token: a bit never counted is 0 throughout (power-up
    /// included), one counted once is 1 for every token (its one step, from the
    /// simulator's initial 0, came before or with the first token: a 0 after it would be
    /// a second step).
    pub constant: BTreeMap<String, bool>,
}

/// The walk's domain, for tests: every `d` code (`None`) or only those in a range (a
/// deliberately incomplete walk, whose "constants" a set run must contradict).
#[derive(Clone, Copy, Debug, Default)]
pub struct Domain {
    pub d: Option<(i64, i64)>,
    /// Leave out walk B.
    pub no_keys: bool,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CosimError + '_ {
    move |source| CosimError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn refuse(why: String) -> CosimError {
    CosimError::Io {
        path: PathBuf::from("range walk"),
        source: std::io::Error::other(why),
    }
}

/// The inputs whose bit-true `d` is `code`: `N = (1, 2^-F_IN, 0)`, `H = (hx, hy, 0)` with
/// `hx 2^F_IN + hy = code 2^(2 F_IN - F_D)`, the sum exact (no rounding). `None` if the
/// formats do not allow it (`F_D > 2 F_IN`, or `hx` out of the input range).
pub fn input_for(d: &Design, code: i64, n: u32) -> Option<Input> {
    let (fi, fd) = (d.fmt.vin.frac_bits, d.fmt.d.frac_bits);
    let sh = (2 * fi).checked_sub(fd)?;
    let s = code << sh;
    let hx = s >> fi;
    let hy = s - (hx << fi);
    let one = 1i64 << fi;
    let v = d.fmt.vin;
    if !(v.contains(hx) && v.contains(one) && v.contains(hy)) {
        return None;
    }
    Some(Input {
        v: [[one, 1, 0], [hx, hy, 0], [0; 3]],
        x: 0,
        n,
    })
}

/// What the stages that read `n` take from the argument stage, from the model's token:
/// paper `(x, back)` (brdf_unit.v's `ag_x`, `ag_back`), explog `(l, back)`
/// (brdf_explog.v's `log_l_l`, `log_l_back`).
pub fn key(d: &Design, t: &crate::device::datapath::Token) -> (i64, bool) {
    let back = t.flags & flag::BACK != 0;
    match d.cfg.unit {
        Unit::Paper => (t.x, back),
        Unit::Explog => (t.xl.l, back),
    }
}

/// The Verilog top of the walk: `tb_brdf.v`'s configuration part and its unit instance
/// (so that the instance names are the coverage run's, `tb_brdf.dut.*`), with the unit's
/// ports as the top's and the tables loaded from `vectors`.
pub fn wrapper(tb: &str, vectors: &Path, unit: Unit) -> Option<String> {
    let lines: Vec<&str> = tb.lines().collect();
    let inc = lines
        .iter()
        .position(|l| l.contains("`include \"params.vh\""))?;
    let nset = lines
        .iter()
        .position(|l| l.trim() == "`ifndef CHEBRDF_NSET")?;
    let nset_end = nset + lines[nset..].iter().position(|l| l.trim() == "`endif")?;
    let inst = lines
        .iter()
        .position(|l| l.trim() == "`ifdef CHEBRDF_NETLIST")?;
    let inst_end = inst + lines[inst..].iter().position(|l| l.trim() == ");")?;
    let vec_ports = "in_n_x, in_n_y, in_n_z, in_h_x, in_h_y, in_h_z, in_l_x, in_l_y, in_l_z, \
                     in_v_x, in_v_y, in_v_z";
    let dir = vectors.display();
    let tables = match unit {
        Unit::Paper => format!("        $readmemh(\"{dir}/rom.hex\", dut.u_rom.mem);\n"),
        Unit::Explog => format!(
            "        $readmemh(\"{dir}/log_rom.hex\", dut.u_log2.u_rom.mem);\n        \
             $readmemh(\"{dir}/exp_rom.hex\", dut.u_exp_rom.mem);\n"
        ),
    };
    let mut s = String::from(
        "// The range walk's top (chebrdf cosim --coverage --ranges, src/rtl/ranges.rs): tb_brdf.v's\n\
         // unit instance with its ports driven by the harness.\n`timescale 1ns / 1ps\n",
    );
    s += &format!(
        "module tb_brdf(clk, rst, ce, in_valid, in_ready, in_exp, {vec_ports}, in_x, out_valid, out);\n"
    );
    for l in &lines[inc..=nset_end] {
        s += l;
        s.push('\n');
    }
    s += &format!(
        "    input wire clk, rst, ce, in_valid;\n    output wire in_ready, out_valid;\n    \
         input wire [W_N-1:0] in_exp;\n    input wire [W_IN-1:0] {vec_ports};\n    \
         input wire [W_X-1:0] in_x;\n    output wire [W_OUT-1:0] out;\n"
    );
    for l in &lines[inst..=inst_end] {
        s += l;
        s.push('\n');
    }
    s += &format!("    initial begin\n{tables}    end\nendmodule\n");
    Some(s)
}

/// One sample's record for the harness.
fn record(d: &Design, i: &Input, code: u32, out: &mut impl Write) -> std::io::Result<()> {
    let m = |v: i64| d.fmt.vin.to_bits(v) as u32;
    let mut b = [0u8; 28];
    for (k, w) in [
        code,
        m(i.v[0][0]),
        m(i.v[0][1]),
        m(i.v[0][2]),
        m(i.v[1][0]),
        m(i.v[1][1]),
        m(i.v[1][2]),
    ]
    .into_iter()
    .enumerate()
    {
        b[4 * k..4 * k + 4].copy_from_slice(&w.to_le_bytes());
    }
    out.write_all(&b)
}

/// How many samples a walk sent.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counts {
    /// Walk A's `d` codes, the distinct keys it found, the `in_exp` codes (all `2^W_N`),
    /// walk B's samples.
    pub d_codes: u64,
    pub keys: u64,
    pub exp_codes: u64,
    pub walk_b: u64,
}

impl Counts {
    /// Samples in all: walk A, walk B and the first one again.
    pub fn samples(&self) -> u64 {
        self.d_codes + self.walk_b + 1
    }
}

/// Checks that the walk can drive the configuration of `d`.
pub fn check(d: &Design) -> Result<(), CosimError> {
    if d.cfg.model != FrontEnd::Blinn || d.cfg.dot_form != DotForm::Product || !d.has_vectors() {
        return Err(refuse(
            "the range walk drives d through a blinn set's product dot form only".into(),
        ));
    }
    match d.cfg.unit {
        Unit::Paper => {}
        Unit::Explog if d.cfg.n_set.is_some() => {
            return Err(refuse(
                "the range walk of an explog set needs in_exp = n (no --n-set)".into(),
            ));
        }
        Unit::Explog => {}
    }
    Ok(())
}

/// Walk B's samples, `(d code, in_exp code)`. Paper: every key (`x`, back) with every code,
/// all of which the Horner steps read. Explog: mul_n reads `(l, n)` pairs (4 G of them),
/// but exp2 and the output stage read only its result `(p, bad)` and back: every key is
/// run through the model's mul_n with every code, and one sample is sent per distinct
/// `(p, bad, back)` (mul_n's own bits are then not claimed: [`in_scope`]).
fn walk_b(d: &Design, keys: &BTreeMap<(i64, bool), i64>, codes: &[u32]) -> Vec<(i64, u32)> {
    let x = match &d.back {
        Back::Paper(_) => {
            return keys
                .values()
                .flat_map(|&k| codes.iter().map(move |&c| (k, c)))
                .collect();
        }
        Back::Explog(x) => x,
    };
    let pf = x.fmt.p;
    let mut seen: Vec<Option<(i64, u32)>> = vec![None; 1usize << (pf.width() + 2)];
    for (&(l, back), &code) in keys {
        for &c in codes {
            let mut ev = 0i64;
            let (p, bad) = x.mul.eval(l, c as i64, &mut ev);
            let i = ((pf.to_bits(p) as usize) << 2) | ((bad as usize) << 1) | back as usize;
            seen[i].get_or_insert((code, c));
        }
    }
    seen.into_iter().flatten().collect()
}

/// Writes every sample of the walk to `out` as harness records (walk A, walk B, the first
/// sample again); each walk-A input is checked against the bit-true model first.
pub fn stream(d: &Design, dom: Domain, out: &mut impl Write) -> Result<Counts, CosimError> {
    check(d)?;
    let n0 = d.exponents()[0];
    let codes: Vec<u32> = (0..1u32 << d.w_n()).collect();
    let (lo, hi) = dom.d.unwrap_or((d.fmt.d.min_raw(), d.fmt.d.max_raw()));
    let mut keys: BTreeMap<(i64, bool), i64> = BTreeMap::new();
    let mut first: Option<Input> = None;
    let pipe = |e| io(Path::new("the walk's harness (stdin)"))(e);
    for (k, code) in (lo..=hi).enumerate() {
        let i = input_for(d, code, n0).ok_or_else(|| {
            refuse(format!(
                "no input reaches d code {code} (formats outside the walk's construction)"
            ))
        })?;
        let t = d.eval(&i);
        if t.d != code {
            return Err(refuse(format!(
                "the walk's input for d code {code} gives d = {} in the bit-true model",
                t.d
            )));
        }
        keys.entry(key(d, &t)).or_insert(code);
        record(d, &i, codes[k % codes.len()], out).map_err(pipe)?;
        first.get_or_insert(i);
    }
    let pairs = match dom.no_keys {
        true => Vec::new(),
        false => walk_b(d, &keys, &codes),
    };
    for &(code, c) in &pairs {
        let i = input_for(d, code, n0).expect("checked in walk A");
        record(d, &i, c, out).map_err(pipe)?;
    }
    if let Some(i) = first {
        record(d, &i, codes[0], out).map_err(pipe)?;
    }
    out.flush().map_err(pipe)?;
    Ok(Counts {
        d_codes: (hi - lo + 1) as u64,
        keys: keys.len() as u64,
        exp_codes: codes.len() as u64,
        walk_b: pairs.len() as u64,
    })
}

/// Runs the walk for the set `vectors` (its manifest's configuration) on the RTL of `rtl`.
pub fn walk(rtl: &Path, vectors: &Path, dom: Domain) -> Result<Walk, CosimError> {
    let start = Instant::now();
    let m = crate::rtl::export::Manifest::read(vectors).map_err(|e| refuse(e.to_string()))?;
    let d = Design::new(&m.config).map_err(|e| refuse(e.to_string()))?;
    check(&d)?;
    let rtl = std::fs::canonicalize(rtl).map_err(io(rtl))?;
    let vectors = std::fs::canonicalize(vectors).map_err(io(vectors))?;
    let tb_path = rtl.join("tb_brdf.v");
    let tb = std::fs::read_to_string(&tb_path).map_err(io(&tb_path))?;
    let work = tempfile::Builder::new()
        .prefix("chebrdf-walk-")
        .tempdir()
        .map_err(io(Path::new("temporary directory")))?;
    let top = wrapper(&tb, &vectors, m.config.unit)
        .ok_or_else(|| refuse(format!("{}: no unit instance found", tb_path.display())))?;
    let (top_path, main) = (work.path().join("walk_top.v"), work.path().join("walk.cpp"));
    std::fs::write(&top_path, top).map_err(io(&top_path))?;
    std::fs::write(&main, WALK_CPP).map_err(io(&main))?;
    let mut sources = vec![main, top_path];
    sources.extend(
        cosim::rtl_sources(&rtl)?
            .into_iter()
            .filter(|p| p.file_name().is_some_and(|n| n != "tb_brdf.v")),
    );
    let flags = cosim::BuildFlags {
        coverage: true,
        ..cosim::BuildFlags::default()
    };
    let build = cosim::build_sources(Simulator::Verilator, &sources, &vectors, &flags)?;
    let exe = build.dir().join("obj_dir").join("Vtb_brdf");
    let mut child = Command::new(&exe)
        .current_dir(build.dir())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(io(&exe))?;
    let stdin = child.stdin.take().expect("piped");
    let writer = std::thread::spawn(move || {
        let mut w = std::io::BufWriter::with_capacity(1 << 20, stdin);
        stream(&d, dom, &mut w)
    });
    let out = child.wait_with_output().map_err(io(&exe))?;
    let counts = writer.join().expect("the walk's writer does not panic")?;
    let samples = counts.samples();
    let said = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() || !said.contains(&format!("WALK taken={samples}")) {
        return Err(refuse(format!(
            "the walk's harness took not all {samples} samples ({}): {said}",
            out.status
        )));
    }
    let dat = build.dir().join("coverage.dat");
    let text = std::fs::read_to_string(&dat).map_err(io(&dat))?;
    let modules = coverage::summarise(&coverage::parse_points(&text));
    let constant = constants_of(&modules, m.config.unit);
    Ok(Walk {
        figures: WalkFigures {
            d_codes: counts.d_codes,
            keys: counts.keys,
            exp_codes: counts.exp_codes,
            walk_b: counts.walk_b,
            samples,
            toggle_bits: modules.iter().map(|m| m.toggle_bits).sum(),
            constant_bits: constant.len(),
            seconds: start.elapsed().as_secs_f64(),
        },
        constant,
    })
}

/// Whether the walk's claim covers bit `name`: the back end's bits, functions of a token's
/// `d` and `in_exp` code (and the control, which the harness moves), not the front end's
/// (`dut.u_front.*`, which sees only the walk's two input vectors) nor the unit's input
/// ports (`dut.in_*`), nor explog's mul_n's (`dut.u_mul_n.*`, of `(l, n)` pairs, not all
/// walked: [`walk_b`]).
pub fn in_scope(name: &str, unit: Unit) -> bool {
    let mul_n = match unit {
        Unit::Paper => false,
        Unit::Explog => name.starts_with("dut.u_mul_n."),
    };
    !(name.starts_with("dut.u_front.") || name.starts_with("dut.in_") || mul_n)
}

/// The bits in scope ([`in_scope`]) a walk counted at most once (never: value 0; once:
/// value 1), with the value.
pub fn constants_of(modules: &[ModuleCoverage], unit: Unit) -> BTreeMap<String, bool> {
    let mut out = BTreeMap::new();
    for m in modules {
        out.extend(m.untoggled.iter().map(|b| (b.clone(), false)));
        out.extend(
            m.toggled_bits
                .iter()
                .filter(|(_, c)| *c <= 1)
                .map(|(b, _)| (b.clone(), true)),
        );
    }
    out.retain(|b, _| in_scope(b, unit));
    out
}

/// The names of a walk's constant bits (what `coverage::with_constants` takes).
pub fn names(w: &Walk) -> BTreeSet<String> {
    w.constant.keys().cloned().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wrapper_keeps_the_testbench_instance() {
        let tb = include_str!("../../rtl_model/tb_brdf.v");
        let w = wrapper(tb, Path::new("/v"), Unit::Paper).expect("instance found");
        assert!(w.contains("module tb_brdf(clk,"));
        assert!(w.contains("`include \"params.vh\""));
        assert!(w.contains(") dut ("));
        assert!(w.contains(".out_valid(out_valid), .out(out)\n    );"));
        assert!(w.contains("$readmemh(\"/v/rom.hex\", dut.u_rom.mem)"));
        assert!(!w.contains("stim_mem"));
        let x = wrapper(tb, Path::new("/v"), Unit::Explog).expect("instance found");
        assert!(x.contains("dut.u_exp_rom.mem"));
    }

    #[test]
    fn walk_inputs_reach_every_d_code_they_are_built_for() {
        let d = Design::new(&crate::device::config::Config::default()).expect("default");
        for code in [
            d.fmt.d.min_raw(),
            -1,
            0,
            1,
            12345,
            1 << 22,
            d.fmt.d.max_raw(),
        ] {
            let i = input_for(&d, code, 1).expect("constructible");
            assert_eq!(d.eval(&i).d, code);
        }
    }
}
