//! The UP5K's longest register-to-register path, block by block: nextpnr-ice40 0.4 writes
//! the placed timing copy's delays as an SDF file (`--sdf`: every cell's arcs, `IOPATH`,
//! every routed net's, `INTERCONNECT`, every register's setup, `SETUPHOLD`), and it has no
//! arc through a SB_MAC16 (docs/calibration.md, "SB_MAC16 timing"). [`longest`] reads it
//! as a graph, gives each block the arcs iCEcube2 has for it (its operands to its output,
//! [`super::dsp::Mac16::through_ns`]) and finds the longest path from a register's clock
//! to a register's input. A path through a DSP is then one path, into and out of the same
//! block: no longer the worst path into any block added to the worst path out of any
//! (`dsp::dsp_bound_ns`, kept beside it in the note), and still a bound for that netlist
//! (every arc at nextpnr's and iCEcube2's worst figures).
//!
//! ```text
//!   placed.sdf --IOPATH CLK -> O: starts; SETUPHOLD: ends; IOPATH, INTERCONNECT: edges
//!              + a SB_MAC16's A/B/C/D -> O: its iCEcube2 delay --> longest path (DAG order)
//! ```

use std::collections::HashMap;

/// The longest paths of an SDF file (ns).
#[derive(Clone, Debug, PartialEq)]
pub struct Longest {
    /// The longest register-to-register path that passes through no DSP (nextpnr's own
    /// critical path of the clock, to its rounding).
    pub fabric_ns: f64,
    /// The longest that passes through one or more, and the first block on it (the SDF's
    /// instance name); `None` where no register path reaches a DSP.
    pub dsp: Option<(f64, String)>,
}

/// The largest number of a delay triple `(min:typ:max)` (ps), as nextpnr reads its own.
fn triple(t: &str) -> Option<f64> {
    t.trim_matches(|c| c == '(' || c == ')')
        .split(':')
        .filter_map(|x| x.parse::<f64>().ok())
        .reduce(f64::max)
}

/// A pin of a DSP instance: its port without the bit index (`A_3` -> `A`).
fn port(pin: &str) -> &str {
    pin.trim_end_matches(|c: char| c.is_ascii_digit())
        .trim_end_matches('_')
}

#[derive(Default)]
struct Graph {
    ids: HashMap<String, usize>,
    out: Vec<Vec<(usize, f64)>>,
    start: Vec<Option<f64>>,
    setup: Vec<Option<f64>>,
    /// The DSP whose arc this node is (its instance name).
    hub: Vec<Option<String>>,
}

impl Graph {
    fn node(&mut self, name: &str) -> usize {
        if let Some(&i) = self.ids.get(name) {
            return i;
        }
        let i = self.out.len();
        self.ids.insert(name.to_string(), i);
        self.out.push(Vec::new());
        self.start.push(None);
        self.setup.push(None);
        self.hub.push(None);
        i
    }
    fn edge(&mut self, a: &str, b: &str, ps: f64) {
        let (a, b) = (self.node(a), self.node(b));
        self.out[a].push((b, ps));
    }
}

/// The longest paths of `sdf` (nextpnr-ice40's `--sdf` of the timing copy, every DSP
/// combinational there), each SB_MAC16 `inst` given `through(inst)` ns from its operands
/// to its output. `None` where the text has no register path.
pub fn longest(sdf: &str, through: &dyn Fn(&str) -> f64) -> Option<Longest> {
    let mut g = Graph::default();
    let (mut ty, mut inst) = (String::new(), String::new());
    let mut dsps: Vec<String> = Vec::new();
    for line in sdf.lines().map(str::trim) {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.first().copied() {
            Some("(CELLTYPE") => ty = w.get(1).unwrap_or(&"").trim_matches(['"', ')']).into(),
            Some("(INSTANCE") => {
                inst = w.get(1).unwrap_or(&"").trim_end_matches(')').into();
                if ty == "ICESTORM_DSP" {
                    dsps.push(inst.clone());
                }
            }
            Some("(INTERCONNECT") if w.len() >= 5 => {
                let d = triple(w[3])?.max(triple(w[4])?);
                g.edge(w[1], w[2], d);
            }
            // A DSP's arcs are nextpnr's registers (CLK -> O, setups): replaced below.
            Some("(IOPATH") if w.len() >= 5 && ty != "ICESTORM_DSP" && ty != "SB_IO" => {
                let d = triple(w[3])?.max(triple(w[4])?);
                let to = g.node(&format!("{inst}/{}", w[2]));
                if w[1] == "CLK" {
                    g.start[to] = Some(g.start[to].unwrap_or(0.0).max(d));
                } else {
                    let from = format!("{inst}/{}", w[1]);
                    g.edge(&from, &format!("{inst}/{}", w[2]), d);
                }
            }
            // (SETUPHOLD (posedge I0) (posedge CLK) (setup) (hold))
            Some("(SETUPHOLD") if w.len() >= 6 && ty == "ICESTORM_LC" => {
                let pin = w[2].trim_end_matches(')');
                let d = triple(w[5])?;
                let n = g.node(&format!("{inst}/{pin}"));
                g.setup[n] = Some(g.setup[n].unwrap_or(0.0).max(d));
            }
            _ => {}
        }
    }
    // Each block: its operand pins -> a hub node (its delay) -> its output pins.
    let dsp_set: std::collections::HashSet<&str> = dsps.iter().map(String::as_str).collect();
    let names: Vec<(String, usize)> = g.ids.iter().map(|(k, &v)| (k.clone(), v)).collect();
    for (name, id) in names {
        let Some((i, pin)) = name.rsplit_once('/') else {
            continue;
        };
        if !dsp_set.contains(i) {
            continue;
        }
        let hub = g.node(&format!("{i}/#through"));
        g.hub[hub] = Some(i.to_string());
        match port(pin) {
            "A" | "B" | "C" | "D" => {
                let ps = through(i) * 1000.0;
                g.out[id].push((hub, ps));
            }
            "O" => g.out[hub].push((id, 0.0)),
            _ => {}
        }
    }
    // Longest arrivals in topological order (iterative depth-first post-order).
    let n = g.out.len();
    let mut order = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    for s in (0..n).filter(|&s| g.start[s].is_some()) {
        if seen[s] {
            continue;
        }
        seen[s] = true;
        let mut stack = vec![(s, 0usize)];
        while let Some((v, k)) = stack.pop() {
            if let Some(&(w, _)) = g.out[v].get(k) {
                stack.push((v, k + 1));
                if !seen[w] {
                    seen[w] = true;
                    stack.push((w, 0));
                }
            } else {
                order.push(v);
            }
        }
    }
    // Arrival (ps) and the first DSP on the longest path to each node.
    let mut arr: Vec<Option<(f64, Option<usize>)>> = vec![None; n];
    for &v in order.iter().rev() {
        if let Some(s) = g.start[v]
            && arr[v].is_none_or(|(a, _)| a < s)
        {
            arr[v] = Some((s, None));
        }
        let Some((a, via)) = arr[v] else { continue };
        let via = via.or(g.hub[v].as_ref().map(|_| v));
        for &(w, d) in &g.out[v] {
            if arr[w].is_none_or(|(b, _)| b < a + d) {
                arr[w] = Some((a + d, via));
            }
        }
    }
    let (mut fabric, mut dsp): (Option<f64>, Option<(f64, usize)>) = (None, None);
    for (&setup, &reached) in g.setup.iter().zip(&arr) {
        let (Some(su), Some((a, via))) = (setup, reached) else {
            continue;
        };
        let t = (a + su) / 1000.0;
        match via {
            None => fabric = Some(fabric.unwrap_or(0.0).max(t)),
            Some(h) if dsp.is_none_or(|(b, _)| b < t) => dsp = Some((t, h)),
            Some(_) => {}
        }
    }
    Some(Longest {
        fabric_ns: fabric?,
        dsp: dsp.map(|(t, h)| (t, g.hub[h].clone().unwrap_or_default())),
    })
}

/// The sentence `fmax_note` adds for the per-block figure: the longest path through a DSP
/// (`ns`, first block `first`) and the bound over all blocks it replaces (`bound`).
pub fn note(ns: f64, first: &str, bound: f64) -> String {
    format!(
        "; read block by block from the placed SDF (each path into a DSP continued through \
         that block only): the longest path through a DSP is {ns:.1} ns ({:.1} MHz, first \
         block {first}), which fmax_mhz takes instead of the {bound:.1} ns bound",
        1000.0 / ns
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two registers through a LUT, and a register through a DSP to another: the fabric
    /// path is the LUT's, the DSP path adds the block's arc to its nets (not another
    /// block's), and a DSP's own CLK arcs start nothing.
    #[test]
    fn paths_through_a_block_take_its_arc() {
        let sdf = r#"(DELAYFILE
  (CELL
    (CELLTYPE "ICESTORM_LC")
    (INSTANCE r1)
    (DELAY
      (ABSOLUTE
        (IOPATH CLK O (1000:1000:1000) (1000:1000:1000))
      )
    )
    (TIMINGCHECK
      (SETUPHOLD (posedge I0) (posedge CLK) (200:200:200) (0:0:0))
    )
  )
  (CELL
    (CELLTYPE "ICESTORM_LC")
    (INSTANCE l)
    (DELAY
      (ABSOLUTE
        (IOPATH I0 O (500:500:500) (600:600:600))
      )
    )
  )
  (CELL
    (CELLTYPE "ICESTORM_DSP")
    (INSTANCE m_DSP)
    (DELAY
      (ABSOLUTE
        (IOPATH CLK O_0 (100:100:100) (100:100:100))
      )
    )
  )
  (CELL
    (CELLTYPE "ICESTORM_LC")
    (INSTANCE r2)
    (DELAY
      (ABSOLUTE
        (IOPATH CLK O (1000:1000:1000) (1000:1000:1000))
      )
    )
    (TIMINGCHECK
      (SETUPHOLD (posedge I0) (posedge CLK) (200:200:200) (0:0:0))
      (SETUPHOLD (posedge I1) (posedge CLK) (300:300:300) (0:0:0))
    )
  )
  (CELL
    (CELLTYPE "top")
    (INSTANCE )
    (DELAY
      (ABSOLUTE
        (INTERCONNECT r1/O l/I0 (400:400:400) (400:400:400))
        (INTERCONNECT l/O r2/I0 (700:700:700) (700:700:700))
        (INTERCONNECT r2/O m_DSP/A_3 (2000:2000:2000) (2000:2000:2000))
        (INTERCONNECT m_DSP/O_5 r1/I0 (3000:3000:3000) (3000:3000:3000))
      )
    )
  )
)"#;
        let l = longest(sdf, &|i| if i == "m_DSP" { 9.05 } else { 0.0 }).unwrap();
        // r1 -> l -> r2: 1.0 + 0.4 + 0.6 + 0.7 + 0.2 setup.
        assert!((l.fabric_ns - 2.9).abs() < 1e-9, "{l:?}");
        // r2 -> DSP -> r1: 1.0 + 2.0 + 9.05 + 3.0 + 0.2.
        let (d, b) = l.dsp.unwrap();
        assert!((d - 15.25).abs() < 1e-9, "{d}");
        assert_eq!(b, "m_DSP");
    }

    #[test]
    fn triples_and_ports() {
        assert_eq!(triple("(1:2:3)"), Some(3.0));
        assert_eq!(triple("(259:259:259))"), Some(259.0));
        assert_eq!(port("A_12"), "A");
        assert_eq!(port("O_0"), "O");
        assert_eq!(port("CLK"), "CLK");
    }
}
