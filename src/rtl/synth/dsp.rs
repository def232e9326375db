//! The UP5K's SB_MAC16 paths, which nextpnr-ice40 0.4 does not time (docs/calibration.md,
//! "SB_MAC16 timing"): its model of a DSP is a set of registers of the block's `CLK` pin,
//! 0.1 ns setup and 0.1 ns clock-to-out on every port whatever the block's configuration,
//! and no arc through the block. A block whose `CLK` is the clock (Yosys packed a register
//! into it) hides its multiplier inside the clock's Fmax; one tied low or left unconnected
//! leaves its paths as cross-domain paths, reported apart.
//!
//! So nextpnr places a *timing copy* of the netlist ([`timing_copy`]): each register Yosys
//! packed into a block (`A_REG` .. `D_REG`, the output registers) is put back as fabric
//! flip-flops beside it (one more net each: conservative), and every block's `CLK` is tied
//! low. Then every register is a fabric register, timed by nextpnr on the clock, and every
//! path into a DSP and out of one is a cross-domain path to or from `$PACKER_GND_NET`,
//! whose worst ones the report names ([`parse_dsp_paths`]). What nextpnr leaves out is
//! added from iCEcube2's timing data (IceStorm's `timings_up5k.txt`, `cost::dsp`): the
//! multiplier's `A/B -> O` delay, and the block's adder after it where the product goes
//! through it ([`Mac16::through_ns`]). [`dsp_bound_ns`] is the longest register-to-register
//! path through DSPs this allows, an upper bound (the worst path in and the worst path out
//! need not meet in one block); where nextpnr's SDF of the copy reads, `sdf::longest`
//! follows each path through its own block instead, and `fmax_mhz` takes that.
//!
//! ```text
//!   netlist.json --packed registers out to the fabric, CLK tied low--> netlist_timing.json
//!     --nextpnr--> the clock's Fmax (every register's paths) + worst path into a DSP, out of
//!     one, between two + the blocks' delays --> dsp_bound_ns --> fmax = min(clock, 1000 / bound)
//! ```

use crate::cost::dsp::{T_MAC16_ADD_NS, T_MAC16_MUL_NS};
use serde_json::Value;

/// nextpnr-ice40 0.4's setup and clock-to-out of every DSP port (no chip-database arc).
const T_NEXTPNR_DSP_NS: f64 = 0.1;

/// The clocks nextpnr-ice40 gives a SB_MAC16 that is not clocked: `CLK` on the constant
/// net (Yosys ties it low when it packs no register) or not connected.
const DSP_CLOCKS: [&str; 2] = ["$PACKER_GND_NET", "<async>"];

/// A SB_MAC16's register controls (holds and resets): tied low in the timing copy.
const CONTROLS: [&str; 10] = [
    "AHOLD", "BHOLD", "CHOLD", "DHOLD", "OHOLDTOP", "OHOLDBOT", "IRSTTOP", "IRSTBOT", "ORSTTOP",
    "ORSTBOT",
];

/// One SB_MAC16 of the timing copy (every one combinational there).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mac16 {
    /// Its output comes through the block's adder (`OUTPUT_SELECT` 0, or 1, the register
    /// after the adder, which the copy moves out): a product's addend, or an output
    /// register Yosys packed.
    pub adder: bool,
}

impl Mac16 {
    /// The block's delay from an operand to its output: the multiplier's, and the adder's
    /// after it where the output comes through it.
    pub fn through_ns(&self) -> f64 {
        T_MAC16_MUL_NS + if self.adder { T_MAC16_ADD_NS } else { 0.0 }
    }
}

/// A `[01]+` parameter of a Yosys JSON netlist.
fn param(c: &Value, name: &str) -> u64 {
    c["parameters"][name]
        .as_str()
        .and_then(|s| u64::from_str_radix(s, 2).ok())
        .unwrap_or(0)
}

fn set_param(c: &mut Value, name: &str, bits: &str) {
    c["parameters"][name] = Value::String(bits.into());
}

/// The netlist nextpnr times on the UP5K, and its SB_MAC16 blocks: [`timing_copy`]'s copy,
/// `None` where the netlist already is one (no block clocked, none with a register).
pub struct TimingCopy {
    pub netlist: Option<Value>,
    pub blocks: Vec<Mac16>,
    /// Each block's cell name in the netlist (parallel to `blocks`), which nextpnr's names
    /// end with (`sdf::longest` gives each its own arc).
    pub names: Vec<String>,
    /// Registers moved out of the blocks (one per input port or output half).
    pub moved: usize,
}

impl TimingCopy {
    /// The delay through the block nextpnr names `inst` (its SDF instance: a hierarchy
    /// prefix, the netlist's cell name, `_DSP`): [`Mac16::through_ns`] of the block whose
    /// name it ends with; the slowest block's where none matches (never less).
    pub fn through_ns(&self, inst: &str) -> f64 {
        let i = inst.replace('\\', "");
        let i = i.trim_end_matches("_DSP");
        let slowest = self
            .blocks
            .iter()
            .map(Mac16::through_ns)
            .fold(0.0, f64::max);
        self.names
            .iter()
            .zip(&self.blocks)
            .filter(|(n, _)| i.ends_with(n.replace('\\', "").as_str()))
            .map(|(_, b)| b.through_ns())
            .reduce(f64::max)
            .unwrap_or(slowest)
    }
}

/// A fabric flip-flop (`SB_DFF`, or `SB_DFFE` where `en` is not constant: its polarity is
/// the block's hold's, inverted, which changes no path) from `d` to `q` on `clk`.
fn flop(clk: &Value, en: &Value, d: Value, q: Value) -> Value {
    let mut c = serde_json::json!({
        "hide_name": 1, "type": "SB_DFF", "parameters": {}, "attributes": {},
        "port_directions": {"C": "input", "D": "input", "Q": "output"},
        "connections": {"C": clk, "D": [d], "Q": [q]},
    });
    if let Some(e) = en.as_array().and_then(|a| a.first()).filter(|e| e.is_u64()) {
        c["type"] = Value::String("SB_DFFE".into());
        c["port_directions"]["E"] = Value::String("input".into());
        c["connections"]["E"] = Value::Array(vec![e.clone()]);
    }
    c
}

/// The timing copy of a Yosys JSON netlist (the module doc): each register packed into
/// a SB_MAC16 moved out as fabric flip-flops on the block's clock, every `CLK` tied low.
pub fn timing_copy(netlist: &Value) -> TimingCopy {
    let mut v = netlist.clone();
    let (mut blocks, mut names, mut moved, mut changed) = (Vec::new(), Vec::new(), 0, false);
    let low = || Value::Array(vec![Value::String("0".into())]);
    let Some(modules) = v["modules"].as_object_mut() else {
        return TimingCopy {
            netlist: None,
            blocks,
            names,
            moved,
        };
    };
    for m in modules.values_mut() {
        let Some(cells) = m["cells"].as_object_mut() else {
            continue;
        };
        // Fresh net numbers above every one in the module.
        let mut next = cells
            .values()
            .flat_map(|c| {
                c["connections"]
                    .as_object()
                    .into_iter()
                    .flat_map(|o| o.values())
            })
            .flat_map(|bits| bits.as_array().into_iter().flatten())
            .filter_map(Value::as_u64)
            .max()
            .unwrap_or(0)
            + 1;
        let mut flops = Vec::new();
        for (name, c) in cells.iter_mut().filter(|(_, c)| c["type"] == "SB_MAC16") {
            let clk = c["connections"]["CLK"].clone();
            // Inputs: each registered port's distinct net bits through a flip-flop.
            for (port, reg, hold) in [
                ("A", "A_REG", "AHOLD"),
                ("B", "B_REG", "BHOLD"),
                ("C", "C_REG", "CHOLD"),
                ("D", "D_REG", "DHOLD"),
            ] {
                if param(c, reg) != 1 {
                    continue;
                }
                let en = c["connections"][hold].clone();
                let mut seen = std::collections::BTreeMap::new();
                if let Some(bits) = c["connections"][port].as_array_mut() {
                    for b in bits.iter_mut().filter(|b| b.is_u64()) {
                        let d = b.as_u64().unwrap_or(0);
                        let q = *seen.entry(d).or_insert_with(|| {
                            next += 1;
                            flops.push(flop(&clk, &en, d.into(), next.into()));
                            next
                        });
                        *b = q.into();
                    }
                }
                set_param(c, reg, "0");
                moved += 1;
            }
            // Outputs: a registered half (the register after the adder) becomes the
            // adder's output and a flip-flop.
            for (sel, hold, range) in [
                ("TOPOUTPUT_SELECT", "OHOLDTOP", 16..32),
                ("BOTOUTPUT_SELECT", "OHOLDBOT", 0..16),
            ] {
                if param(c, sel) != 1 {
                    continue;
                }
                let en = c["connections"][hold].clone();
                if let Some(bits) = c["connections"]["O"].as_array_mut() {
                    for b in bits[range].iter_mut().filter(|b| b.is_u64()) {
                        next += 1;
                        flops.push(flop(&clk, &en, next.into(), b.clone()));
                        *b = next.into();
                    }
                }
                set_param(c, sel, "00");
                moved += 1;
            }
            // The registers' controls: no register is left in the block for them (a hold of
            // an unregistered half drives none in the real block either).
            for port in CONTROLS {
                if c["connections"].get(port).is_some() {
                    c["connections"][port] = low();
                }
            }
            blocks.push(Mac16 {
                adder: param(c, "TOPOUTPUT_SELECT") == 0 || param(c, "BOTOUTPUT_SELECT") == 0,
            });
            names.push(name.clone());
            if c["connections"]["CLK"] != low() {
                c["connections"]["CLK"] = low();
                // An unconnected CLK has no direction either (nextpnr needs one).
                c["port_directions"]["CLK"] = Value::String("input".into());
                changed = true;
            }
        }
        for (i, f) in flops.into_iter().enumerate() {
            cells.insert(format!("$chebrdf$dsp_reg${i}"), f);
        }
    }
    TimingCopy {
        netlist: (changed || moved > 0).then_some(v),
        blocks,
        names,
        moved,
    }
}

/// The worst paths of a `--report` file that touch an unclocked SB_MAC16 (ns, as nextpnr
/// reports them, its 0.1 ns setup and clock-to-out of a block included).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DspPaths {
    /// From a register (or pin) to a DSP's input (0 where none).
    pub into: f64,
    /// From a DSP's output to a register (0 where none).
    pub out: f64,
    /// From one DSP's output to another's input (a split product's slices), and whether
    /// it ends at the second one's adder operand (C or D) rather than its multiplier's.
    pub between: Option<(f64, bool)>,
}

/// [`DspPaths`] of a report, `None` where it has no path to or from a DSP.
pub fn parse_dsp_paths(text: &str) -> Option<DspPaths> {
    let v: Value = serde_json::from_str(text).ok()?;
    let mut p = DspPaths {
        into: 0.0,
        out: 0.0,
        between: None,
    };
    let mut any = false;
    let is_dsp = |clock: &str| DSP_CLOCKS.iter().any(|d| clock.contains(d));
    for c in v["critical_paths"].as_array()? {
        let (from, to) = (c["from"].as_str()?, c["to"].as_str()?);
        let delay: f64 = c["path"]
            .as_array()?
            .iter()
            .filter_map(|p| p["delay"].as_f64())
            .sum();
        // The wrapper's own pins (`sin`, `sout`) are `<async>` too: a path into or out of
        // a DSP has a DSP cell (nextpnr's packer names them `*_DSP`) in its end segment
        // (nextpnr 0.4 names the startpoint as the first segment's `to` or `from`).
        let at_dsp = |p: Option<&Value>| {
            p.is_some_and(|p| {
                ["from", "to"]
                    .iter()
                    .any(|k| p[k]["cell"].as_str().is_some_and(|n| n.ends_with("_DSP")))
            })
        };
        let path = c["path"].as_array()?;
        let (first, last) = (at_dsp(path.first()), at_dsp(path.last()));
        match (is_dsp(from) && first, is_dsp(to) && last) {
            (false, true) if !is_dsp(from) => p.into = p.into.max(delay),
            (true, false) if !is_dsp(to) => p.out = p.out.max(delay),
            (true, true) => {
                let port = path
                    .last()
                    .and_then(|s| s["to"]["port"].as_str())
                    .unwrap_or("");
                let cd = port.starts_with('C') || port.starts_with('D');
                if p.between.is_none_or(|(b, _)| delay > b) {
                    p.between = Some((delay, cd));
                }
            }
            _ => continue,
        }
        any = true;
    }
    any.then_some(p)
}

/// The longest register-to-register path through DSPs (ns) that the worst paths `p`, as
/// nextpnr reports them on the timing copy, allow for its `blocks` (every one
/// combinational there): the worst path in, the slowest block ([`Mac16::through_ns`]),
/// where one block feeds another the path between and the second block (its adder only,
/// where the path ends at its C or D operand), and the worst path out, nextpnr's 0.1 ns
/// of each block end taken off. A bound over the whole netlist: the worst path in and the
/// worst path out need not meet in one block.
pub fn dsp_bound_ns(p: &DspPaths, blocks: &[Mac16]) -> f64 {
    let edge = |ns: f64| (ns - T_NEXTPNR_DSP_NS).max(0.0);
    let through = blocks.iter().map(Mac16::through_ns).fold(0.0, f64::max);
    let chain = p.between.map_or(0.0, |(b, cd)| {
        edge(edge(b)) + if cd { T_MAC16_ADD_NS } else { through }
    });
    edge(p.into) + through + chain + edge(p.out)
}

/// What the UP5K's `fmax_mhz` is made of, for its `fmax_note` (docs/calibration.md,
/// "SB_MAC16 timing").
pub fn note(clock_mhz: f64, p: &DspPaths, bound: f64, moved: usize) -> String {
    format!(
        "SB_MAC16 paths timed by hand: nextpnr-ice40 0.4 has no delay through a DSP, so it \
         placed a timing copy of the netlist ({moved} register(s) Yosys packed into DSPs \
         moved out beside them, every DSP's CLK tied low, so that each path into or out of \
         one is a cross-domain path: worst {:.1} ns in, {:.1} ns out{}) and iCEcube2's \
         delays were added ({T_MAC16_MUL_NS} ns through a multiplier, {T_MAC16_ADD_NS} \
         more through its adder): at most {bound:.1} ns register to register through DSPs \
         ({:.1} MHz), the fabric's paths {clock_mhz:.1} MHz; fmax_mhz is the lower",
        p.into,
        p.out,
        p.between.map_or(String::new(), |(b, _)| format!(
            ", {b:.1} ns from one DSP to another"
        )),
        1000.0 / bound
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mac(params: &[(&str, &str)], conn: Value) -> Value {
        let mut p = serde_json::Map::new();
        for (k, v) in params {
            p.insert(k.to_string(), Value::String(v.to_string()));
        }
        serde_json::json!({"type": "SB_MAC16", "parameters": p, "port_directions": {},
                           "connections": conn})
    }

    fn netlist(cells: Vec<Value>) -> Value {
        let mut m = serde_json::Map::new();
        for (i, c) in cells.into_iter().enumerate() {
            m.insert(format!("c{i}"), c);
        }
        serde_json::json!({"modules": {"top": {"cells": m}}})
    }

    fn cells(v: &Value) -> &serde_json::Map<String, Value> {
        v["modules"]["top"]["cells"].as_object().unwrap()
    }

    /// A block as `dsp_map.v` leaves it needs no copy; one with A and its output
    /// registered (as `mul_n`'s slice after a cut) gets one flip-flop per distinct A bit
    /// and per output bit, on its clock with its hold, and is left combinational with its
    /// CLK tied low.
    #[test]
    fn the_timing_copy_moves_packed_registers_out() {
        let comb = mac(
            &[("TOPOUTPUT_SELECT", "11"), ("BOTOUTPUT_SELECT", "11")],
            serde_json::json!({"CLK": ["0"], "A": [5, 6], "O": (100..132).collect::<Vec<_>>()}),
        );
        let t = timing_copy(&netlist(vec![comb.clone()]));
        assert!(t.netlist.is_none());
        assert_eq!(t.blocks, vec![Mac16 { adder: false }]);

        let mut o: Vec<Value> = (100..132).map(Value::from).collect();
        o[20] = Value::String("x".into());
        let reg = mac(
            &[
                ("A_REG", "1"),
                ("TOPOUTPUT_SELECT", "01"),
                ("BOTOUTPUT_SELECT", "11"),
            ],
            serde_json::json!({"CLK": [2], "AHOLD": [3], "OHOLDTOP": ["0"],
                               "A": [5, 6, 6, "0"], "B": [7], "O": o}),
        );
        let t = timing_copy(&netlist(vec![reg, comb]));
        let c = t.netlist.unwrap();
        assert_eq!(t.moved, 2);
        assert_eq!(
            t.blocks,
            vec![Mac16 { adder: true }, Mac16 { adder: false }]
        );
        let cs = cells(&c);
        let b = &cs["c0"];
        assert_eq!(b["connections"]["CLK"], serde_json::json!(["0"]));
        assert_eq!(b["connections"]["AHOLD"], serde_json::json!(["0"]));
        assert_eq!(b["parameters"]["A_REG"], "0");
        assert_eq!(b["parameters"]["TOPOUTPUT_SELECT"], "00");
        // A: two distinct nets, two flip-flops (enable AHOLD); the output's top half, 15
        // nets (one bit undriven), fifteen (no enable).
        let flops: Vec<&Value> = cs
            .iter()
            .filter(|(k, _)| k.starts_with("$chebrdf$dsp_reg$"))
            .map(|(_, v)| v)
            .collect();
        assert_eq!(flops.len(), 2 + 15);
        let a: Vec<&Value> = flops
            .iter()
            .filter(|f| f["type"] == "SB_DFFE")
            .copied()
            .collect();
        assert_eq!(a.len(), 2);
        for f in &a {
            assert_eq!(f["connections"]["C"], serde_json::json!([2]));
            assert_eq!(f["connections"]["E"], serde_json::json!([3]));
        }
        let ds: Vec<u64> = a
            .iter()
            .map(|f| f["connections"]["D"][0].as_u64().unwrap())
            .collect();
        assert_eq!(ds, vec![5, 6]);
        let qa = |i: usize| b["connections"]["A"][i].clone();
        assert_eq!(qa(1), qa(2));
        assert_eq!(qa(3), "0");
        assert_ne!(qa(0), Value::from(5));
        // The block's output bit 16 now drives a flip-flop whose Q is the old net 116.
        let q116 = flops
            .iter()
            .find(|f| f["connections"]["Q"][0] == 116)
            .unwrap();
        assert_eq!(q116["connections"]["D"][0], b["connections"]["O"][16]);
        assert_eq!(b["connections"]["O"][0], 100);
        // An unconnected CLK is tied low with a direction.
        let u = mac(&[], serde_json::json!({}));
        let c = timing_copy(&netlist(vec![u])).netlist.unwrap();
        assert_eq!(cells(&c)["c0"]["port_directions"]["CLK"], "input");
    }

    /// The paths to and from the constant net's clock and `<async>` that end at a DSP are
    /// read from a report; the wrapper's `<async>` pins and paths of the clock are not.
    #[test]
    fn dsp_paths_are_the_cross_domain_ones_that_touch_a_dsp() {
        let path = |from: &str, to: &str, a: &str, b: &str, d: &[f64]| {
            let p: Vec<String> = d
                .iter()
                .map(|x| {
                    format!(
                        "{{\"delay\": {x}, \"from\": {{\"cell\": \"{a}\"}}, \"to\": {{\"cell\": \"{b}\", \"port\": \"C_3\"}}}}"
                    )
                })
                .collect();
            format!(
                "{{\"from\": \"{from}\", \"to\": \"{to}\", \"path\": [{}]}}",
                p.join(", ")
            )
        };
        let (clk, gnd, asy) = (
            "posedge clk$glb",
            "posedge $PACKER_GND_NET_$glb_clk",
            "<async>",
        );
        let r = format!(
            "{{\"fmax\": {{}}, \"critical_paths\": [{}, {}, {}, {}, {}, {}]}}",
            path(clk, clk, "r_DFFLC", "s_DFFLC", &[1.0, 2.0]),
            path(clk, gnd, "r_DFFLC", "m_DSP", &[3.0, 4.25]),
            path(gnd, clk, "m_DSP", "s_DFFLC", &[10.0, 30.0]),
            path(gnd, gnd, "m_DSP", "m_DSP", &[0.5]),
            path(clk, asy, "r_DFFLC", "sout$sb_io", &[50.0]),
            path(asy, clk, "n_DSP", "s_DFFLC", &[45.0]),
        );
        assert_eq!(
            parse_dsp_paths(&r),
            Some(DspPaths {
                into: 7.25,
                out: 45.0,
                between: Some((0.5, true))
            })
        );
        let none = format!(
            "{{\"critical_paths\": [{}]}}",
            path(clk, clk, "a", "b", &[1.0])
        );
        assert_eq!(parse_dsp_paths(&none), None);
    }

    /// The bound by hand: in + the slowest block + out, and where one block feeds another
    /// the path between and the second block (its adder alone from C/D).
    #[test]
    fn the_bound_adds_what_nextpnr_leaves_out() {
        let p = |into, out, between| DspPaths { into, out, between };
        let (mul, add) = (Mac16 { adder: false }, Mac16 { adder: true });
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(
            dsp_bound_ns(&p(7.1, 5.1, None), &[mul]),
            7.0 + 9.05 + 5.0
        ));
        assert!(close(
            dsp_bound_ns(&p(7.1, 5.1, None), &[mul, add]),
            7.0 + 9.05 + 5.26 + 5.0
        ));
        assert!(close(
            dsp_bound_ns(&p(7.1, 5.1, Some((3.2, false))), &[mul]),
            7.0 + 9.05 + 3.0 + 9.05 + 5.0
        ));
        assert!(close(
            dsp_bound_ns(&p(7.1, 5.1, Some((3.2, true))), &[mul]),
            7.0 + 9.05 + 3.0 + 5.26 + 5.0
        ));
        assert!(close(dsp_bound_ns(&p(0.0, 5.1, None), &[mul]), 9.05 + 5.0));
    }

    /// A block's SDF instance (hierarchy prefix, cell name, `_DSP`) finds its own arc;
    /// one that matches no name gets the slowest block's.
    #[test]
    fn through_ns_follows_the_blocks_name() {
        let c = TimingCopy {
            netlist: None,
            blocks: vec![Mac16 { adder: false }, Mac16 { adder: true }],
            names: vec!["u_a.p_SB_MAC16_O".into(), "u_b.q_SB_MAC16_O".into()],
            moved: 0,
        };
        assert_eq!(c.through_ns("u.u_a.p_SB_MAC16_O_DSP"), T_MAC16_MUL_NS);
        let both = T_MAC16_MUL_NS + T_MAC16_ADD_NS;
        assert_eq!(c.through_ns("u.u_b.q_SB_MAC16_O_DSP"), both);
        assert_eq!(c.through_ns("u.other_DSP"), both);
    }
}
