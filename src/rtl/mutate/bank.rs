//! All mutants in one netlist, as YosysHQ's MCY builds them: every listed mutation is
//! applied with `mutate -ctrl mutsel W k`, so that the netlist behaves as mutant `k` when its
//! control input `mutsel` is `k` and as the original when it is 0. The testbench is then
//! compiled once (Verilator's build is the slow part of a run) and each mutant is a run with
//! the plusarg `+mutsel=k`, ended at its first mismatch.
//!
//! ```text
//!   design.il + every line k --mutate -ctrl mutsel W k+1--> bank.il, bank.json
//!   bank.json: the modules with a mutsel port and where each is instantiated
//!        --add -input mutsel W, connect -port CELL mutsel mutsel (up to the top)--> bank.v
//!   bank.v + chebrdf_mutants (the top's ports, mutsel from +mutsel=K, 0 without it)
//!        --tb_brdf.v with CHEBRDF_NETLIST=chebrdf_mutants--> one build, a run per mutant
//! ```
//!
//! `mutate` puts `mutsel` on the module it mutates only (every instance of that module
//! then shares it); the parents get the port here, so one value at the top selects the
//! mutant wherever it lies. With `mutsel = k` every other mutation's multiplexer passes the
//! original signal, so the run is that of mutant `k`'s own netlist: `tests/mutate.rs`
//! checks the verdicts and first failing cycles of both ways on a sample.

use super::yosys::{self, Elaborated, Mutation};
use super::{MutateError, Result, io};
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// The name of the wrapper module around the bank (the testbench's `CHEBRDF_NETLIST`).
pub const WRAPPER: &str = "chebrdf_mutants";

/// The control value that selects mutant `k` (index in the list without `none`).
pub fn select(k: usize) -> usize {
    k + 1
}

/// Bits of `mutsel` for `n` mutants (and 0, the original).
fn width(n: usize) -> usize {
    (usize::BITS - n.leading_zeros()).max(1) as usize
}

/// The bank's Verilog file (the wrapper included).
pub fn path(e: &Elaborated) -> PathBuf {
    e.work.join("bank.v")
}

/// A module of `bank.json`: whether it has the `mutsel` port, its instances of modules of
/// the design (cell name, module), and its ports in order (name, input?, bits).
struct Module {
    has_mutsel: bool,
    instances: Vec<(String, String)>,
    ports: Vec<(String, bool, usize)>,
}

fn modules(json: &serde_json::Value) -> BTreeMap<String, Module> {
    let empty = serde_json::Map::new();
    let all = json["modules"].as_object().unwrap_or(&empty);
    all.iter()
        .map(|(name, m)| {
            let ports_json = m["ports"].as_object().unwrap_or(&empty);
            let ports = ports_json
                .iter()
                .map(|(p, v)| {
                    let bits = v["bits"].as_array().map_or(1, Vec::len);
                    (p.clone(), v["direction"] == "input", bits)
                })
                .collect();
            let instances = m["cells"]
                .as_object()
                .unwrap_or(&empty)
                .iter()
                .filter_map(|(c, v)| {
                    let ty = v["type"].as_str()?;
                    all.contains_key(ty).then(|| (c.clone(), ty.to_string()))
                })
                .collect();
            let module = Module {
                has_mutsel: ports_json.contains_key("mutsel"),
                instances,
                ports,
            };
            (name.clone(), module)
        })
        .collect()
}

/// The script that gives every ancestor of a mutated module the `mutsel` port and
/// connects it through each instance, up to the top.
fn wiring(mods: &BTreeMap<String, Module>, w: usize) -> String {
    let mut need: BTreeSet<&str> = mods
        .iter()
        .filter(|(_, m)| m.has_mutsel)
        .map(|(n, _)| n.as_str())
        .collect();
    // Up the hierarchy until no parent is added (it is a tree of a few levels).
    loop {
        let parents: Vec<&str> = mods
            .iter()
            .filter(|(p, m)| {
                !need.contains(p.as_str())
                    && m.instances.iter().any(|(_, t)| need.contains(t.as_str()))
            })
            .map(|(p, _)| p.as_str())
            .collect();
        if parents.is_empty() {
            break;
        }
        need.extend(parents);
    }
    let mut s = String::new();
    for (name, m) in mods {
        if !need.contains(name.as_str()) {
            continue;
        }
        if !m.has_mutsel {
            s += &format!("add -input mutsel {w} {name}\n");
        }
        let cells: Vec<&str> = m
            .instances
            .iter()
            .filter(|(_, t)| need.contains(t.as_str()))
            .map(|(c, _)| c.as_str())
            .collect();
        if !cells.is_empty() {
            s += &format!("cd {name}\n");
            for c in cells {
                s += &format!("connect -port {c} mutsel mutsel\n");
            }
            s += "cd ..\n";
        }
    }
    s
}

/// The wrapper: the top's ports, `mutsel` from the plusarg `+mutsel=K` (0 without it).
fn wrapper(top: &str, ports: &[(String, bool, usize)], w: usize) -> String {
    let names: Vec<&str> = ports.iter().map(|(n, _, _)| n.as_str()).collect();
    let mut s = format!(
        "\n// The bank's wrapper: mutant K with +mutsel=K, the original without it.\nmodule {WRAPPER}({});\n",
        names.join(", ")
    );
    for (n, input, bits) in ports {
        let dir = if *input { "input" } else { "output" };
        let range = if *bits > 1 {
            format!("[{}:0] ", bits - 1)
        } else {
            String::new()
        };
        s += &format!("  {dir} {range}{n};\n");
    }
    s += &format!(
        "  reg [{hi}:0] mutsel = {w}'d0;\n  initial if (!$value$plusargs(\"mutsel=%d\", mutsel)) mutsel = {w}'d0;\n",
        hi = w - 1
    );
    let conns: Vec<String> = names.iter().map(|n| format!(".{n}({n})")).collect();
    s += &format!(
        "  {top} dut({}, .mutsel(mutsel));\nendmodule\n",
        conns.join(", ")
    );
    s
}

/// Writes the bank of `ms` (mutant `k` at `mutsel = select(k)`) to [`path`].
pub fn write(e: &Elaborated, ms: &[Mutation]) -> Result<PathBuf> {
    let w = width(ms.len());
    let mut script = String::from("read_rtlil design.il\n");
    for (k, m) in ms.iter().enumerate() {
        let rest = m.command.strip_prefix("mutate ").unwrap_or(&m.command);
        script += &format!("mutate -ctrl mutsel {w} {} {rest}\n", select(k));
    }
    script += "write_rtlil bank.il\nwrite_json bank.json\n";
    yosys::run(
        &e.work,
        &script,
        "bank",
        "applying the mutations with -ctrl",
    )?;
    let json_path = e.work.join("bank.json");
    let text = std::fs::read_to_string(&json_path).map_err(io(&json_path))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|err| MutateError::Yosys {
            step: "reading bank.json",
            log: err.to_string(),
        })?;
    let mods = modules(&json);
    let top = mods.get(e.top).ok_or_else(|| MutateError::Yosys {
        step: "reading bank.json",
        log: format!("no module {}", e.top),
    })?;
    let ports: Vec<(String, bool, usize)> = top
        .ports
        .iter()
        .filter(|(n, _, _)| n != "mutsel")
        .cloned()
        .collect();
    let script = format!(
        "read_rtlil bank.il\n{}hierarchy -top {top}\ncheck -assert\nwrite_verilog -noattr bank.v\n",
        wiring(&mods, w),
        top = e.top
    );
    yosys::run(&e.work, &script, "bank_wiring", "wiring mutsel to the top")?;
    let path = path(e);
    let mut text = std::fs::read_to_string(&path).map_err(io(&path))?;
    text += &wrapper(e.top, &ports, w);
    std::fs::write(&path, text).map_err(io(&path))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutsel_is_wide_enough() {
        // 0 is the original, 1..=n the mutants.
        assert_eq!(width(1), 1);
        assert_eq!(width(2), 2);
        assert_eq!(width(3), 2);
        assert_eq!(width(200), 8);
        assert_eq!(width(255), 8);
        assert_eq!(width(256), 9);
    }

    #[test]
    fn the_port_goes_up_to_the_top() {
        // top -> mid -> leaf (mutated); other is mutated and a child of top; lone is not.
        let json: serde_json::Value = serde_json::json!({"modules": {
            "top": {"ports": {"a": {"direction": "input", "bits": [2, 3]}},
                    "cells": {"u_mid": {"type": "mid"}, "u_other": {"type": "other"},
                              "u_lone": {"type": "lone"}, "add1": {"type": "$add"}}},
            "mid": {"ports": {}, "cells": {"u_leaf": {"type": "leaf"}}},
            "leaf": {"ports": {"mutsel": {"direction": "input", "bits": [4]}}, "cells": {}},
            "other": {"ports": {"mutsel": {"direction": "input", "bits": [5]}}, "cells": {}},
            "lone": {"ports": {}, "cells": {}}
        }});
        let s = wiring(&modules(&json), 3);
        assert!(s.contains("add -input mutsel 3 mid\n"), "{s}");
        assert!(s.contains("add -input mutsel 3 top\n"), "{s}");
        assert!(!s.contains("mutsel 3 leaf") && !s.contains("lone"), "{s}");
        assert!(
            s.contains("cd mid\nconnect -port u_leaf mutsel mutsel\ncd ..\n"),
            "{s}"
        );
        assert!(s.contains("connect -port u_mid mutsel mutsel\n"), "{s}");
        assert!(s.contains("connect -port u_other mutsel mutsel\n"), "{s}");
        let w = wrapper("top", &[("a".into(), true, 2), ("y".into(), false, 1)], 3);
        assert!(
            w.contains("input [1:0] a;") && w.contains("output y;"),
            "{w}"
        );
        assert!(w.contains("top dut(.a(a), .y(y), .mutsel(mutsel));"), "{w}");
    }
}
