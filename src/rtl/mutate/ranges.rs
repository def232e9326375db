//! The range facts of a survivor's module: the bits the range walk (`rtl::ranges`) shows 0
//! for every token and at power-up, in every instance of the mutated module, written as
//! `sat -set gold.WIRE[BIT] 0` constraints on the original's side of the module's miter.
//!
//! ```text
//!   walk: dut.g_angle.u_angle_root.u_q.rnd[20] = 0 always   design.il: cells -> instance paths
//!        \\                                                   /
//!         facts of module M = the bits 0 in every instance of M (its own wires only)
//!         --> miter gold(M) = mutant(M) with gold's facts set: proven | not
//! ```
//!
//! Sound: the facts hold in the unit for every input it can be given (the walk is a proof
//! of that, rtl::ranges), so the original module's inputs in the unit all satisfy the
//! constraints, and a mutant equal to it wherever they hold is equal to it in the unit.
//! Only bits 0 throughout are used: they hold at power-up too, where the miter's registers
//! start (`-set-init-zero`), so no constraint can contradict the initial state and make
//! a sequential proof vacuous. A bit the walk counts once (1 for every token but maybe 0
//! at power-up) is left out for that reason.

use std::collections::{BTreeMap, BTreeSet};

/// Each module's instance paths below `top` (`g_angle.u_angle_root.u_q`; the top's is
/// empty), from an RTLIL dump (`design.il`), and each module's own wire names.
pub struct Hierarchy {
    pub instances: BTreeMap<String, Vec<String>>,
    pub wires: BTreeMap<String, BTreeSet<String>>,
}

/// An RTLIL name without its leading backslash (public names) as Verilator prints it.
fn plain(name: &str) -> &str {
    name.strip_prefix('\\').unwrap_or(name)
}

impl Hierarchy {
    /// Reads the modules, their cells (submodule instances) and wires from `il`.
    pub fn parse(il: &str, top: &str) -> Hierarchy {
        let mut cells: BTreeMap<String, Vec<(String, String)>> = BTreeMap::new();
        let mut wires: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        let mut module: Option<String> = None;
        for line in il.lines() {
            let w: Vec<&str> = line.split_whitespace().collect();
            match w.as_slice() {
                ["module", name] => module = Some(plain(name).to_string()),
                ["cell", ty, name] if !ty.starts_with('$') || ty.starts_with("$paramod") => {
                    if let Some(m) = &module {
                        cells
                            .entry(m.clone())
                            .or_default()
                            .push((plain(ty).to_string(), plain(name).to_string()));
                    }
                }
                ["wire", .., name] if name.starts_with('\\') => {
                    if let Some(m) = &module {
                        wires
                            .entry(m.clone())
                            .or_default()
                            .insert(plain(name).to_string());
                    }
                }
                _ => {}
            }
        }
        let mut instances: BTreeMap<String, Vec<String>> = BTreeMap::new();
        let mut stack = vec![(top.to_string(), String::new())];
        while let Some((m, path)) = stack.pop() {
            for (ty, name) in cells.get(&m).into_iter().flatten() {
                let p = if path.is_empty() {
                    name.clone()
                } else {
                    format!("{path}.{name}")
                };
                stack.push((ty.clone(), p));
            }
            instances.entry(m).or_default().push(path);
        }
        Hierarchy { instances, wires }
    }

    /// The bits of `module`'s own wires that are 0 in every one of its instances,
    /// `zero` naming them as the walk does (`dut.PATH.WIRE[BIT]`), as `(wire, bit)`.
    pub fn facts(&self, module: &str, zero: &BTreeSet<String>) -> Vec<(String, u32)> {
        let module = plain(module);
        let (Some(paths), Some(wires)) = (self.instances.get(module), self.wires.get(module))
        else {
            return Vec::new();
        };
        let mut common: Option<BTreeSet<(String, u32)>> = None;
        for path in paths {
            let prefix = match path.is_empty() {
                true => "dut.".to_string(),
                false => format!("dut.{path}."),
            };
            let here: BTreeSet<(String, u32)> = zero
                .iter()
                .filter_map(|n| {
                    let rest = n.strip_prefix(&prefix)?;
                    let (wire, bit) = match rest.strip_suffix(']') {
                        Some(r) => {
                            let (w, b) = r.rsplit_once('[')?;
                            (w, b.parse().ok()?)
                        }
                        None => (rest, 0),
                    };
                    wires.contains(wire).then(|| (wire.to_string(), bit))
                })
                .collect();
            common = Some(match common {
                None => here,
                Some(c) => c.intersection(&here).cloned().collect(),
            });
        }
        common.unwrap_or_default().into_iter().collect()
    }
}

/// The `sat` options that set `facts` on the original (`gold.`) side of a miter: one
/// `-set` per run of consecutive bits of a wire.
pub fn set_options(facts: &[(String, u32)]) -> String {
    let mut out = String::new();
    let mut i = 0;
    while i < facts.len() {
        let (w, lo) = &facts[i];
        let mut hi = *lo;
        while i + 1 < facts.len() && facts[i + 1].0 == *w && facts[i + 1].1 == hi + 1 {
            hi += 1;
            i += 1;
        }
        let bits = hi - lo + 1;
        out += &format!(" -set gold.{w}[{hi}:{lo}] {bits}'b0");
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const IL: &str = "module \\top\n  wire width 4 \\w\n  cell $paramod$ab\\rq \\g_a.u_p\n  end\n  cell $paramod$ab\\rq \\u_q\n  end\n  cell $add $add$1\n  end\nend\nmodule $paramod$ab\\rq\n  wire width 8 \\rnd\n  wire \\g_fit.in_range\nend\n";

    #[test]
    fn facts_are_the_bits_zero_in_every_instance() {
        let h = Hierarchy::parse(IL, "top");
        let mut got = h.instances["$paramod$ab\\rq"].clone();
        got.sort();
        assert_eq!(got, ["g_a.u_p", "u_q"]);
        let zero: BTreeSet<String> = [
            "dut.g_a.u_p.rnd[7]",
            "dut.g_a.u_p.rnd[6]",
            "dut.g_a.u_p.rnd[5]",
            "dut.u_q.rnd[7]",
            "dut.u_q.rnd[6]",
            "dut.u_q.g_fit.in_range",
            "dut.g_a.u_p.g_fit.in_range",
            "dut.u_q.nowire[1]",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let f = h.facts("$paramod$ab\\rq", &zero);
        assert_eq!(
            f,
            [
                ("g_fit.in_range".to_string(), 0),
                ("rnd".to_string(), 6),
                ("rnd".to_string(), 7)
            ]
        );
        assert_eq!(
            set_options(&f),
            " -set gold.g_fit.in_range[0:0] 1'b0 -set gold.rnd[7:6] 2'b0"
        );
        // The top's own wires: path "dut.".
        let top: BTreeSet<String> = ["dut.w[2]".to_string()].into();
        assert_eq!(h.facts("top", &top), [("w".to_string(), 2)]);
    }
}
