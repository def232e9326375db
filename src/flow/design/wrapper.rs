//! The package's top module, `chebrdf_top`: the unit (`brdf_unit` or `brdf_explog`) with
//! every parameter fixed to the chosen configuration's value, read from the exported set's
//! `params.vh`, and its tables named as files beside it (`rom.hex`, or `log_rom.hex` and
//! `exp_rom.hex`, loaded by `$readmemh` from the tool's working directory unless the
//! `*_FILE` parameters say otherwise). Its ports are the unit's, at fixed widths.
//!
//! ```text
//!   params.vh --values--> chebrdf_top #(ROM_FILE) ( unit ports ) --> brdf_unit #(ARG=.., W_IN=.., CUT_..=..)
//! ```

use crate::device::config::Unit;
use std::collections::BTreeMap;

/// The parameters both tops declare alike and in this order: the exponent port's and the
/// shared front end's (`brdf_front`, which each top instantiates with them).
const FRONT: &[&str] = &["N_MAX", "W_N", "W_IN", "F_IN", "W_D", "F_D"];

/// The front end's cut parameters, then its depths (each top passes them to `brdf_front`;
/// in its list they stand before the unit's own cuts and before its own depths).
const FRONT_CUTS: &[&str] = &["CUT_DOT", "CUT_DOT_LN", "CUT_REFLECT", "CUT_DOT_VR"];
const FRONT_DEPTHS: &[&str] = &["DEPTH_DOT", "DEPTH_DOT_LN", "DEPTH_REFLECT", "DEPTH_DOT_VR"];

/// The paper unit's parameters, as `rtl_model/brdf_unit.v` declares them (the ROM's file
/// apart), as lists read one after the other.
const PAPER: &[&[&str]] = &[
    &["ARG", "MODEL", "MICRO"],
    FRONT,
    &[
        "W_S",
        "F_S",
        "W_K",
        "F_K",
        "W_Q",
        "F_Q",
        "W_X",
        "F_X",
        "W_XS",
        "W_AB",
        "F_AB",
        "W_C",
        "C_SIGNED",
        "W_E",
        "W_T",
        "W_Y",
        "W_OUT",
        "REFLECTED",
        "R_DOT",
        "R_REFLECT",
        "R_SQRT",
        "R_POLY",
        "R_X",
        "R_T",
        "R_OUT",
        "OVF",
        "K1",
        "K2",
        "ROM_W",
        "N_WORDS",
        "N_BASE",
    ],
];

/// The paper unit's cut parameters (present when the set defines CHEBRDF_CUTS).
const PAPER_CUTS: &[&[&str]] = &[
    FRONT_CUTS,
    &[
        "CUT_SQRT",
        "CUT_POLY",
        "CUT_ANGLE_X",
        "CUT_HORNER1",
        "CUT_HORNER2",
    ],
    FRONT_DEPTHS,
    &[
        "DEPTH_ANGLE_ROOT",
        "DEPTH_ANGLE_X",
        "DEPTH_HORNER1",
        "DEPTH_HORNER2",
    ],
];

/// The explog unit's parameters, as `rtl_model/brdf_explog.v` declares them.
const EXPLOG: &[&[&str]] = &[
    &["MODEL"],
    FRONT,
    &[
        "W_X",
        "W_OUT",
        "R_DOT",
        "R_REFLECT",
        "R_OUT",
        "R_LOG",
        "R_P",
        "R_EXP",
        "OVF",
        "LOG_SEG_BITS",
        "LOG_FR",
        "LOG_FC",
        "LOG_W_A",
        "LOG_W_B",
        "LOG_W_C",
        "LOG_ROM_W",
        "W_LOG_K",
        "W_LOG_T",
        "F_LOG_T",
        "W_LOG_L",
        "W_L",
        "F_L",
        "W_P",
        "F_P",
        "EXP_SEG_BITS",
        "EXP_FR",
        "EXP_FC",
        "EXP_W_A",
        "EXP_W_B",
        "EXP_W_C",
        "EXP_ROM_W",
        "W_EXP_T",
        "F_EXP_T",
        "W_EXP_E",
        "F_EXP_E",
        "W_EXP_I",
        "W_EXP_Y",
        "I_MAX",
    ],
];

const EXPLOG_CUTS: &[&[&str]] = &[
    FRONT_CUTS,
    &[
        "CUT_LOG_T",
        "CUT_LOG_L",
        "CUT_MUL_N",
        "CUT_EXP_T",
        "CUT_EXP_Y",
    ],
    FRONT_DEPTHS,
    &[
        "DEPTH_LOG_T",
        "DEPTH_LOG_L",
        "DEPTH_MUL_N",
        "DEPTH_EXP_T",
        "DEPTH_EXP_Y",
    ],
];

/// The `localparam integer NAME = VALUE;` lines of a `params.vh`, and whether it defines
/// the cuts.
pub fn params(text: &str) -> (BTreeMap<String, i64>, bool) {
    let mut m = BTreeMap::new();
    for line in text.lines() {
        let Some(rest) = line.trim().strip_prefix("localparam integer ") else {
            continue;
        };
        let Some((name, value)) = rest.split_once('=') else {
            continue;
        };
        let value = value.split(';').next().unwrap_or("").trim();
        if let Ok(v) = value.parse::<i64>() {
            m.insert(name.trim().to_string(), v);
        }
    }
    let cuts = text.lines().any(|l| l.trim() == "`define CHEBRDF_CUTS");
    (m, cuts)
}

/// The text of `chebrdf_top.v` for a set's `params.vh`; `describe` heads it (the
/// configuration in words). An error names a parameter the file lacks.
pub fn top(params_vh: &str, unit: Unit, describe: &str) -> Result<String, String> {
    let (p, cuts) = params(params_vh);
    let get = |n: &str| {
        p.get(n)
            .copied()
            .ok_or_else(|| format!("params.vh has no {n}"))
    };
    let module = unit.rtl_top();
    let (names, cut_names) = match unit {
        Unit::Paper => (PAPER, PAPER_CUTS),
        Unit::Explog => (EXPLOG, EXPLOG_CUTS),
    };
    let mut list: Vec<String> = vec![];
    let cut_names: &[&[&str]] = if cuts { cut_names } else { &[] };
    for n in names.iter().chain(cut_names).flat_map(|l| l.iter()) {
        list.push(format!(".{n}({})", get(n)?));
    }
    // log_norm's cuts, where the set names them (CHEBRDF_CUT_LOG_NORM).
    if let (Some(c), Some(d)) = (p.get("CUT_LOG_NORM"), p.get("DEPTH_LOG_NORM")) {
        list.push(format!(".CUT_LOG_NORM({c})"));
        list.push(format!(".DEPTH_LOG_NORM({d})"));
    }
    // The dot product's distance form, where the set defines it (CHEBRDF_DOT_FORM).
    if let Some(f) = p.get("DOT_FORM") {
        list.push(format!(".DOT_FORM({f})"));
    }
    let files = match unit {
        Unit::Paper => {
            list.push(".ROM_FILE(ROM_FILE)".into());
            "    parameter ROM_FILE = \"rom.hex\""
        }
        Unit::Explog => {
            list.push(".LOG_ROM_FILE(LOG_ROM_FILE)".into());
            list.push(".EXP_ROM_FILE(EXP_ROM_FILE)".into());
            "    parameter LOG_ROM_FILE = \"log_rom.hex\",\n    parameter EXP_ROM_FILE = \"exp_rom.hex\""
        }
    };
    let (w_n, w_in, w_x, w_out) = (get("W_N")?, get("W_IN")?, get("W_X")?, get("W_OUT")?);
    let mut params_text = String::new();
    for chunk in list.chunks(6) {
        params_text += &format!("        {}", chunk.join(", "));
        params_text += ",\n";
    }
    let params_text = params_text.trim_end_matches(",\n").to_string();
    let vec_ports: Vec<String> = ["n", "h", "l", "v"]
        .iter()
        .flat_map(|v| ["x", "y", "z"].map(|c| format!("in_{v}_{c}")))
        .collect();
    let port_decl: String = vec_ports
        .iter()
        .map(|n| format!("    input  wire [{}:0] {n},\n", w_in - 1))
        .collect();
    let port_conn: Vec<String> = vec_ports.iter().map(|n| format!(".{n}({n})")).collect();
    Ok(format!(
        "// chebrdf_top: {module} with the parameters chebrdf design chose, fixed.\n\
         // {describe}\n\
         // Latency {lat} cycles, initiation interval {ii}. The tables are read by $readmemh from\n\
         // the files named below, relative to the working directory of the simulator or the\n\
         // synthesis tool (override the *_FILE parameters to move them).\n\
         module chebrdf_top #(\n{files}\n) (\n\
         \x20   input  wire clk,\n\
         \x20   input  wire rst,\n\
         \x20   input  wire ce,\n\
         \x20   input  wire in_valid,\n\
         \x20   output wire in_ready,\n\
         \x20   input  wire [{wn}:0] in_exp,\n\
         {port_decl}\
         \x20   input  wire [{wx}:0] in_x,\n\
         \x20   output wire out_valid,\n\
         \x20   output wire [{wo}:0] out\n\
         );\n\
         \x20   {module} #(\n{params_text}\n    ) u_unit (\n\
         \x20       .clk(clk), .rst(rst), .ce(ce), .in_valid(in_valid), .in_ready(in_ready),\n\
         \x20       .in_exp(in_exp),\n\
         \x20       {conn},\n\
         \x20       .in_x(in_x), .out_valid(out_valid), .out(out)\n\
         \x20   );\n\
         endmodule\n",
        lat = get("LATENCY")?,
        ii = get("INTERVAL")?,
        wn = w_n - 1,
        wx = w_x - 1,
        wo = w_out - 1,
        conn = port_conn.join(", "),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_are_read_and_a_missing_one_is_named() {
        let (p, cuts) = params(
            "// x\nlocalparam integer W_IN             =         20;  // sQ1.18\n`define CHEBRDF_CUTS\n",
        );
        assert_eq!(p["W_IN"], 20);
        assert!(cuts);
        let e = top("localparam integer ARG = 0;\n", Unit::Paper, "").unwrap_err();
        assert_eq!(e, "params.vh has no MODEL");
    }
}
