//! The command line's bad-input battery (issue 2, item 8): every case gives one `error:`
//! line, a failure exit and no file left behind, across every command, flag, config file,
//! CSV, OBJ, vector set and output path that can be wrong.
//!
//! Every case runs the real binary in a fresh temporary directory, with relative paths, so
//! that "no file left behind" is checked by listing that directory afterwards.
//!
//! Over 700 lines because it is one table of cases (`CASES`) run by one test, which also
//! checks that the case names are unique; splitting the table would only scatter it.

mod common;

use common::{chebrdf, is_char_device, listing};
use std::collections::BTreeSet;
use std::path::Path;
use tempfile::TempDir;

/// One bad-input case: the arguments, the files (path, contents) and directories to create
/// in the temporary working directory first, and a substring the `error:` line must contain.
///
/// A directory written `+i:NAME` is made immutable (`chattr +i`) once created: the one kind
/// of unwritable directory that stops root too (permission bits do not), on file systems
/// that support the flag (ext4, xfs, btrfs). Directories are made before files, so a file
/// may go inside one.
struct Case {
    name: &'static str,
    args: &'static [&'static str],
    files: &'static [(&'static str, &'static str)],
    dirs: &'static [&'static str],
    expect: &'static str,
}

const fn case(name: &'static str, args: &'static [&'static str], expect: &'static str) -> Case {
    Case {
        name,
        args,
        files: &[],
        dirs: &[],
        expect,
    }
}

const fn with_file(
    name: &'static str,
    args: &'static [&'static str],
    file: &'static [(&'static str, &'static str)],
    expect: &'static str,
) -> Case {
    Case {
        name,
        args,
        files: file,
        dirs: &[],
        expect,
    }
}

const fn in_dirs(
    name: &'static str,
    args: &'static [&'static str],
    dirs: &'static [&'static str],
    files: &'static [(&'static str, &'static str)],
    expect: &'static str,
) -> Case {
    Case {
        name,
        args,
        files,
        dirs,
        expect,
    }
}

const GOOD_BLINN: &str = "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,1,5\n";

/// What `export::is_vector_set` takes for a vector set: enough for the refusals below.
const SET_MANIFEST: (&str, &str) = ("vec/manifest.json", r#"{"format": "chebrdf-vectors"}"#);

/// The cases. Those where a run would write a file pass `--dump out.csv` and/or
/// `--vcd out.vcd`; the working directory must hold only the inputs afterwards. The CSV
/// cases use `--n-max 64` to keep the coefficient table small (the ROM is built before the
/// inputs are read).
const CASES: &[Case] = &[
    // --- widths -----------------------------------------------------------------------
    // With the per-n scale the ROM's A and B words are of order one, so any w_coef >= 4
    // holds them (sign, one integer bit, two fraction bits: see
    // `narrowest_coefficient_width_is_accepted_and_bit_exact`); 3 and below cannot and are
    // rejected.
    case(
        "w_coef too narrow for the coefficients",
        &["sim", "--w-coef", "3", "--count", "10", "--dump", "out.csv"],
        "w_coef = 3 is outside the accepted range",
    ),
    with_file(
        "w_coef too narrow, from the config file",
        &[
            "sim", "--config", "c.json", "--count", "10", "--vcd", "out.vcd",
        ],
        &[("c.json", r#"{"w_coef": 2}"#)],
        "w_coef = 2",
    ),
    case("w_in 0", &["sim", "--w-in", "0"], "w_in = 0 is outside"),
    case("w_d 0", &["sim", "--w-d", "0"], "w_d = 0 is outside"),
    case("w_x 0", &["sim", "--w-x", "0"], "w_x = 0 is outside"),
    case(
        "w_coef 0",
        &["sim", "--w-coef", "0"],
        "w_coef = 0 is outside",
    ),
    case("w_x 27", &["sim", "--w-x", "27"], "w_x = 27 is outside"),
    case("w_in 27", &["sim", "--w-in", "27"], "w_in = 27 is outside"),
    case("w_d 64", &["sim", "--w-d", "64"], "w_d = 64 is outside"),
    case(
        "w_coef 1000",
        &["sim", "--w-coef", "1000"],
        "w_coef = 1000 is outside",
    ),
    case(
        "w_x beyond u32",
        &["sim", "--w-x", "4294967296"],
        "'--w-x <W_X>'",
    ),
    case(
        "w_d too wide for w_x in angle mode",
        &["sim", "--w-d", "26", "--w-x", "8"],
        "w_d = 26 is too wide for w_x = 8",
    ),
    case("w_out 0", &["sim", "--w-out", "0"], "w_out = 0 is outside"),
    case(
        "w_out 17",
        &["sim", "--w-out", "17"],
        "w_out = 17 is outside",
    ),
    // --- n_max, tol ---------------------------------------------------------------------
    case("n_max 0", &["sim", "--n-max", "0"], "n_max = 0 is outside"),
    case(
        "n_max beyond the limit",
        &["sim", "--n-max", "4097"],
        "n_max = 4097 is outside the accepted range 1..=4096",
    ),
    case(
        "tol 0",
        &["sim", "--tol", "0"],
        "tol = 0 must be a number in (0, 1)",
    ),
    case("tol 1", &["sim", "--tol", "1"], "tol = 1 must be"),
    case("tol -1", &["sim", "--tol", "-1"], "tol = -1 must be"),
    case("tol=-1", &["sim", "--tol=-1"], "tol = -1 must be"),
    case("tol nan", &["sim", "--tol", "nan"], "tol = NaN must be"),
    case("tol inf", &["sim", "--tol", "inf"], "tol = inf must be"),
    case("tol abc", &["sim", "--tol", "abc"], "'--tol <TOL>'"),
    // --- modes --------------------------------------------------------------------------
    case(
        "unknown --arg",
        &["sim", "--arg", "foo"],
        "unknown value `foo` (expected one of: angle, cosine, core)",
    ),
    case(
        "unknown --model",
        &["sim", "--model", "foo"],
        "unknown value `foo` (expected one of: blinn, phong)",
    ),
    case(
        "unknown --micro",
        &["sim", "--micro", "foo"],
        "unknown value `foo` (expected one of: parallel, shared)",
    ),
    case(
        "unknown --coef",
        &["sim", "--coef", "foo"],
        "unknown coefficient source `foo`",
    ),
    case(
        "unknown --workload",
        &["sim", "--workload", "foo"],
        "unknown workload `foo`",
    ),
    case(
        "unknown --overflow",
        &["sim", "--overflow", "foo"],
        "unknown overflow mode `foo`",
    ),
    case(
        "law with cosine",
        &[
            "sim", "--coef", "law", "--arg", "cosine", "--dump", "out.csv",
        ],
        "coef = law is defined only for the angle variable",
    ),
    case(
        "unknown rounding mode",
        &["sim", "--rounding", "foo"],
        "unknown rounding mode `foo`",
    ),
    case(
        "unknown --round-at point",
        &["sim", "--round-at", "foo=trunc"],
        "--round-at: unknown point `foo`",
    ),
    case(
        "unknown --round-at mode",
        &["sim", "--round-at", "x=foo"],
        "--round-at `x=foo`: unknown rounding mode `foo`",
    ),
    case(
        "malformed --round-at",
        &["sim", "--round-at", "x"],
        "--round-at `x` is not of the form POINT=MODE",
    ),
    case(
        "--count 0",
        &[
            "sim", "--count", "0", "--dump", "out.csv", "--vcd", "out.vcd",
        ],
        "--count must be at least 1",
    ),
    case(
        "--count not a number",
        &["sim", "--count", "many"],
        "'--count <COUNT>'",
    ),
    with_file(
        "--inputs with --workload",
        &["sim", "--inputs", "in.csv", "--workload", "hard"],
        &[("in.csv", GOOD_BLINN)],
        "cannot be used with",
    ),
    // --- config files ---------------------------------------------------------------------
    with_file(
        "config malformed JSON",
        &["sim", "--config", "c.json", "--dump", "out.csv"],
        &[("c.json", r#"{"w_x": 12,"#)],
        "config file c.json: EOF while parsing",
    ),
    with_file(
        "config empty",
        &["sim", "--config", "c.json"],
        &[("c.json", "")],
        "config file c.json: EOF while parsing",
    ),
    with_file(
        "config unknown key",
        &["sim", "--config", "c.json", "--dump", "out.csv"],
        &[("c.json", r#"{"w_y": 12}"#)],
        "config file c.json: unknown field `w_y`",
    ),
    with_file(
        "config unknown rounding point",
        &["sim", "--config", "c.json"],
        &[("c.json", r#"{"rounding": {"foo": "trunc"}}"#)],
        "unknown field `foo`",
    ),
    with_file(
        "config wrong type",
        &["sim", "--config", "c.json"],
        &[("c.json", r#"{"w_x": "12"}"#)],
        "config file c.json: invalid type: string \"12\", expected u32",
    ),
    with_file(
        "config negative width",
        &["sim", "--config", "c.json"],
        &[("c.json", r#"{"w_x": -1}"#)],
        "invalid value: integer `-1`, expected u32",
    ),
    with_file(
        "config unknown mode",
        &["sim", "--config", "c.json"],
        &[("c.json", r#"{"model": "foo"}"#)],
        "unknown variant `foo`, expected `blinn` or `phong`",
    ),
    with_file(
        "config duplicate key",
        &["sim", "--config", "c.json"],
        &[("c.json", r#"{"w_x": 12, "w_x": 13}"#)],
        "duplicate field `w_x`",
    ),
    // serde would read an array as the struct's fields in order.
    with_file(
        "config is a JSON array",
        &[
            "sim", "--config", "c.json", "--count", "10", "--dump", "out.csv",
        ],
        &[("c.json", r#"["phong", "cosine"]"#)],
        "config file c.json: expected a JSON object",
    ),
    with_file(
        "config value out of range",
        &["sim", "--config", "c.json"],
        &[("c.json", r#"{"w_out": 17}"#)],
        "w_out = 17 is outside",
    ),
    case(
        "config missing",
        &["sim", "--config", "missing.json", "--dump", "out.csv"],
        "config file missing.json: cannot read it",
    ),
    Case {
        name: "config is a directory",
        args: &["sim", "--config", "cdir", "--dump", "out.csv"],
        files: &[],
        dirs: &["cdir"],
        expect: "config file cdir: cannot read it",
    },
    // --- inputs CSV -------------------------------------------------------------------------
    case(
        "inputs missing",
        &[
            "sim",
            "--n-max",
            "64",
            "--inputs",
            "missing.csv",
            "--dump",
            "out.csv",
        ],
        "missing.csv: No such file or directory",
    ),
    Case {
        name: "inputs is a directory",
        args: &[
            "sim", "--n-max", "64", "--inputs", "idir", "--dump", "out.csv",
        ],
        files: &[],
        dirs: &["idir"],
        expect: "idir: Is a directory",
    },
    with_file(
        "inputs empty",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "")],
        "inputs file in.csv, line 1: the file is empty",
    ),
    with_file(
        "inputs header only",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n")],
        "no data rows after the header",
    ),
    with_file(
        "inputs wrong header",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "a,b,c\n0,0,1\n")],
        "inputs file in.csv, line 1: header `a,b,c` does not match",
    ),
    with_file(
        "inputs blinn header for phong",
        &[
            "sim", "--model", "phong", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", GOOD_BLINN)],
        "expected `nx,ny,nz,lx,ly,lz,vx,vy,vz,n` for the phong front end",
    ),
    with_file(
        "inputs short row",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[(
            "in.csv",
            "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,1,5\n0,0,1,0,0,1\n",
        )],
        "line 3: 6 fields, expected 7",
    ),
    with_file(
        "inputs non-number",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,x,1,5\n")],
        "line 2: column `hy`: `x` is not a number",
    ),
    with_file(
        "inputs empty field",
        &["sim", "--n-max", "64", "--inputs", "in.csv"],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,,0,1,5\n")],
        "column `hx`: empty field is not a number",
    ),
    with_file(
        "inputs NaN",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,NaN,1,5\n")],
        "column `hy`: `NaN` is not finite",
    ),
    with_file(
        "inputs inf",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,inf,5\n")],
        "column `hz`: `inf` is not finite",
    ),
    with_file(
        "inputs -inf exponent",
        &["sim", "--n-max", "64", "--inputs", "in.csv"],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,1,-inf\n")],
        "column `n`: `-inf` is not finite",
    ),
    with_file(
        "inputs n = 0",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,1,0\n")],
        "column `n`: `0` is outside 1..=64",
    ),
    with_file(
        "inputs n > n_max",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[(
            "in.csv",
            "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,1,64\n0,0,1,0,0,1,65\n",
        )],
        "line 3: column `n`: `65` is outside 1..=64",
    ),
    with_file(
        "inputs fractional n",
        &["sim", "--n-max", "64", "--inputs", "in.csv"],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,1,2.5\n")],
        "`2.5` is not an integer",
    ),
    with_file(
        "inputs component 3.0",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,3.0,0,0,1,5\n")],
        "column `nz`: `3.0` is outside [-2, 2)",
    ),
    with_file(
        "inputs phong component -3",
        &[
            "sim", "--model", "phong", "--n-max", "64", "--inputs", "in.csv", "--vcd", "out.vcd",
        ],
        &[(
            "in.csv",
            "nx,ny,nz,lx,ly,lz,vx,vy,vz,n\n0,0,1,0,0,1,0,0,-3,5\n",
        )],
        "column `vz`: `-3` is outside [-2, 2)",
    ),
    with_file(
        "inputs core x out of range",
        &[
            "sim", "--arg", "core", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "x,n\n3,5\n")],
        "column `x`: `3` is outside [0, 2) radians",
    ),
    // --- output files -----------------------------------------------------------------------
    case(
        "--dump into a nonexistent directory",
        &["sim", "--count", "10", "--dump", "nodir/out.csv"],
        "nodir/out.csv: the directory nodir does not exist",
    ),
    case(
        "--vcd into a nonexistent directory, with a good --dump",
        &[
            "sim",
            "--count",
            "10",
            "--dump",
            "out.csv",
            "--vcd",
            "nodir/out.vcd",
        ],
        "nodir/out.vcd: the directory nodir does not exist",
    ),
    Case {
        name: "--dump to a directory",
        args: &["sim", "--count", "10", "--dump", "odir"],
        files: &[],
        dirs: &["odir"],
        expect: "odir: is a directory",
    },
    Case {
        name: "--vcd to a directory",
        args: &["sim", "--count", "10", "--vcd", "odir"],
        files: &[],
        dirs: &["odir"],
        expect: "odir: is a directory",
    },
    // A full disk: the error must surface, even though the buffered writes only fail when
    // flushed at the end.
    case(
        "--dump /dev/full",
        &["sim", "--count", "100", "--dump", "/dev/full"],
        "/dev/full: No space left on device",
    ),
    case(
        "--vcd /dev/full",
        &["sim", "--count", "100", "--vcd", "/dev/full"],
        "/dev/full: No space left on device",
    ),
    case(
        "--dump /dev/full with a good --vcd",
        &[
            "sim",
            "--count",
            "100",
            "--vcd",
            "out.vcd",
            "--dump",
            "/dev/full",
        ],
        "/dev/full: No space left on device",
    ),
    // --- coeffs ---------------------------------------------------------------------------
    case(
        "coeffs --n 0",
        &["coeffs", "--n", "0"],
        "--n must be at least 1",
    ),
    case(
        "coeffs --n beyond the limit",
        &["coeffs", "--n", "5000"],
        "--n 5000 goes beyond 4096",
    ),
    case(
        "coeffs --n-range reversed",
        &["coeffs", "--n-range", "5..2"],
        "--n-range 5..2 is empty or starts below 1",
    ),
    case(
        "coeffs --n-range from 0",
        &["coeffs", "--n-range", "0..5"],
        "--n-range 0..5 is empty or starts below 1",
    ),
    case(
        "coeffs --n-range abc",
        &["coeffs", "--n-range", "abc"],
        "--n-range `abc` is not of the form LO..HI",
    ),
    case(
        "coeffs --n-range 1..abc",
        &["coeffs", "--n-range", "1..abc"],
        "--n-range: `abc` is not an integer",
    ),
    case(
        "coeffs --n-range beyond the limit",
        &["coeffs", "--n-range", "1..5000"],
        "--n-range 1..5000 goes beyond 4096",
    ),
    case(
        "coeffs --n with --n-range",
        &["coeffs", "--n", "3", "--n-range", "1..5"],
        "cannot be used with",
    ),
    case(
        "coeffs --tol 2",
        &["coeffs", "--n", "5", "--tol", "2"],
        "the tolerance must be a finite number in (0, 1), got 2",
    ),
    case(
        "coeffs --tol 0",
        &["coeffs", "--n", "5", "--tol", "0"],
        "the tolerance must be a finite number in (0, 1), got 0",
    ),
    case(
        "coeffs --tol -0.5",
        &["coeffs", "--n", "5", "--tol", "-0.5"],
        "got -0.5",
    ),
    case(
        "coeffs --tol nan",
        &["coeffs", "--n", "5", "--tol", "nan"],
        "got NaN",
    ),
    case(
        "coeffs law with cosine",
        &["coeffs", "--coef", "law", "--arg", "cosine"],
        "the `law` source is not available for the cosine variable",
    ),
    case(
        "coeffs unknown --arg",
        &["coeffs", "--arg", "foo"],
        "'--arg <ARG>'",
    ),
    case(
        "unknown command",
        &["simulate"],
        "unrecognized subcommand 'simulate'",
    ),
    // --- issue 7: sample counts -------------------------------------------------------------
    case(
        "--count beyond the limit",
        &[
            "sim",
            "--count",
            "18446744073709551615",
            "--dump",
            "out.csv",
        ],
        "--count 18446744073709551615 is more than the 1000000000 samples",
    ),
    case(
        "--count beyond u64",
        &["sim", "--count", "18446744073709551616"],
        "'--count <COUNT>'",
    ),
    case(
        "--count negative",
        &["sim", "--count", "-5"],
        "unexpected argument '-5'",
    ),
    with_file(
        "--count beyond the limit with --inputs",
        &[
            "sim",
            "--n-max",
            "64",
            "--inputs",
            "in.csv",
            "--count",
            "9999999999",
        ],
        &[("in.csv", GOOD_BLINN)],
        "--count 9999999999 is more than",
    ),
    // --- issue 7: more malformed and truncated files ----------------------------------------
    with_file(
        "config truncated inside a key",
        &["sim", "--config", "c.json", "--dump", "out.csv"],
        &[("c.json", r#"{"w_"#)],
        "config file c.json: EOF while parsing a string",
    ),
    with_file(
        "config tol overflows f64",
        &["sim", "--config", "c.json"],
        &[("c.json", r#"{"tol": 1e999}"#)],
        "config file c.json: number out of range",
    ),
    with_file(
        "config NaN (not JSON)",
        &["sim", "--config", "c.json"],
        &[("c.json", r#"{"tol": NaN}"#)],
        "config file c.json: expected value",
    ),
    with_file(
        "config n_max beyond u32",
        &["sim", "--config", "c.json"],
        &[("c.json", r#"{"n_max": 4294967296}"#)],
        "expected u32",
    ),
    with_file(
        "config n_max 0",
        &["sim", "--config", "c.json", "--vcd", "out.vcd"],
        &[("c.json", r#"{"n_max": 0}"#)],
        "n_max = 0 is outside",
    ),
    with_file(
        "inputs component 1e400 (infinite once parsed)",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1e400,0,0,1,5\n")],
        "column `nz`: `1e400` is not finite",
    ),
    with_file(
        "inputs extra column",
        &["sim", "--n-max", "64", "--inputs", "in.csv"],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n,w\n0,0,1,0,0,1,5,1\n")],
        "8 columns, expected 7",
    ),
    with_file(
        "inputs truncated in the last row",
        &[
            "sim", "--n-max", "64", "--inputs", "in.csv", "--dump", "out.csv",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,1,5\n0,0,1,0,0,")],
        "line 3: 6 fields, expected 7",
    ),
    with_file(
        "inputs n = 1e20",
        &["sim", "--n-max", "64", "--inputs", "in.csv"],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,1,1e20\n")],
        "column `n`: `1e20` is outside 1..=64",
    ),
    with_file(
        "inputs core x NaN",
        &[
            "sim", "--arg", "core", "--n-max", "64", "--inputs", "in.csv",
        ],
        &[("in.csv", "x,n\nnan,5\n")],
        "column `x`: `nan` is not finite",
    ),
    // --- issue 7: output paths that cannot be written ---------------------------------------
    with_file(
        "--dump under a path that is a file",
        &["sim", "--count", "10", "--dump", "afile/out.csv"],
        &[("afile", "x")],
        "afile/out.csv: afile is not a directory",
    ),
    in_dirs(
        "--dump into an immutable directory",
        &["sim", "--count", "10", "--dump", "ro/out.csv"],
        &["+i:ro"],
        &[],
        "ro/out.csv: Operation not permitted",
    ),
    in_dirs(
        "--vcd into an immutable directory, with a good --dump",
        &[
            "sim",
            "--count",
            "10",
            "--dump",
            "out.csv",
            "--vcd",
            "ro/out.vcd",
        ],
        &["+i:ro"],
        &[],
        "ro/out.vcd: Operation not permitted",
    ),
    // sysfs lets nobody, root included, create a file at its top.
    case(
        "--dump into /sys",
        &["sim", "--count", "10", "--dump", "/sys/chebrdf-battery.csv"],
        "/sys/chebrdf-battery.csv: ",
    ),
    // --- issue 7: export ------------------------------------------------------------------
    case(
        "export --count 0",
        &["export", "--n-max", "64", "--out", "vec", "--count", "0"],
        "--count must be at least 1",
    ),
    case(
        "export --count beyond the limit",
        &[
            "export",
            "--n-max",
            "64",
            "--out",
            "vec",
            "--count",
            "1000000001",
        ],
        "--count 1000000001 is more than",
    ),
    case(
        "export --mid-reset not a cycle",
        &["export", "--out", "vec", "--mid-reset", "soon"],
        "`soon` is not a cycle number, `auto` or `none`",
    ),
    with_file(
        "export --out onto a file",
        &["export", "--n-max", "64", "--count", "10", "--out", "vec"],
        &[("vec", "not a directory")],
        "vec exists and is not a directory",
    ),
    with_file(
        "export --out onto a file, with --force",
        &[
            "export", "--n-max", "64", "--count", "10", "--out", "vec", "--force",
        ],
        &[("vec", "not a directory")],
        "vec exists and is not a directory",
    ),
    case(
        "export --out into a missing parent",
        &[
            "export",
            "--n-max",
            "64",
            "--count",
            "10",
            "--out",
            "nodir/vec",
        ],
        "nodir/vec: the parent directory nodir does not exist",
    ),
    with_file(
        "export --out under a path that is a file",
        &[
            "export",
            "--n-max",
            "64",
            "--count",
            "10",
            "--out",
            "afile/vec",
        ],
        &[("afile", "x")],
        "afile/vec: Not a directory",
    ),
    in_dirs(
        "export --out onto a directory that is not a vector set",
        &["export", "--n-max", "64", "--count", "10", "--out", "vec"],
        &["vec"],
        &[("vec/notes.txt", "mine")],
        "vec exists and is not a chebrdf vector set",
    ),
    in_dirs(
        "export --force onto a directory that is not a vector set",
        &[
            "export", "--n-max", "64", "--count", "10", "--out", "vec", "--force",
        ],
        &["vec"],
        &[("vec/notes.txt", "mine")],
        "refusing to replace it",
    ),
    in_dirs(
        "export --force onto a set whose manifest is truncated",
        &[
            "export", "--n-max", "64", "--count", "10", "--out", "vec", "--force",
        ],
        &["vec"],
        &[("vec/manifest.json", r#"{"format": "chebrdf-vec"#)],
        "vec exists and is not a chebrdf vector set",
    ),
    in_dirs(
        "export onto a vector set without --force",
        &["export", "--n-max", "64", "--count", "10", "--out", "vec"],
        &["vec"],
        &[SET_MANIFEST],
        "vec already holds a vector set; pass --force to replace it",
    ),
    in_dirs(
        "export into an immutable directory",
        &[
            "export", "--n-max", "64", "--count", "10", "--out", "ro/vec",
        ],
        &["+i:ro"],
        &[],
        "ro/vec: Operation not permitted",
    ),
    case(
        "export into /sys",
        &[
            "export",
            "--n-max",
            "64",
            "--count",
            "10",
            "--out",
            "/sys/chebrdf-battery",
        ],
        "/sys/chebrdf-battery: ",
    ),
    case(
        "export --vcd /dev/full",
        &[
            "export",
            "--n-max",
            "64",
            "--count",
            "50",
            "--out",
            "vec",
            "--vcd",
            "/dev/full",
        ],
        "/dev/full: No space left on device",
    ),
    case(
        "export --vcd into a missing directory",
        &[
            "export",
            "--n-max",
            "64",
            "--count",
            "10",
            "--out",
            "vec",
            "--vcd",
            "nodir/x.vcd",
        ],
        "nodir/x.vcd: the directory nodir does not exist",
    ),
    with_file(
        "export --inputs with NaN",
        &[
            "export", "--n-max", "64", "--inputs", "in.csv", "--out", "vec",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,NaN,1,5\n")],
        "column `hy`: `NaN` is not finite",
    ),
    with_file(
        "export --inputs n above n_max",
        &[
            "export", "--n-max", "64", "--inputs", "in.csv", "--out", "vec",
        ],
        &[("in.csv", "nx,ny,nz,hx,hy,hz,n\n0,0,1,0,0,1,65\n")],
        "column `n`: `65` is outside 1..=64",
    ),
    case(
        "export w_out 0",
        &["export", "--w-out", "0", "--out", "vec"],
        "w_out = 0 is outside",
    ),
    // --- issue 7: cosim, render, bench ------------------------------------------------------
    in_dirs(
        "cosim on a directory that is not a vector set",
        &["cosim", "vec"],
        &["vec"],
        &[("vec/manifest.json", "{}")],
        "vec is not a vector directory",
    ),
    case(
        "cosim --sim unknown",
        &["cosim", "--sim", "modelsim", "vec"],
        "unknown simulator `modelsim`",
    ),
    case(
        "render --n 0",
        &["render", "--n", "0", "--size", "16", "--out", "r"],
        "--n 0 is outside the device's range",
    ),
    case(
        "render --n above n_max",
        &[
            "render", "--n-max", "64", "--n", "8,65", "--size", "16", "--out", "r",
        ],
        "--n 65 is outside the device's range 1..=64",
    ),
    case(
        "render --size 0",
        &["render", "--n", "8", "--size", "0", "--out", "r"],
        "--size 0 is outside 16..=2048",
    ),
    case(
        "render --size huge",
        &["render", "--n", "8", "--size", "4000000000", "--out", "r"],
        "--size 4000000000 is outside",
    ),
    case(
        "render --elevation nan",
        &[
            "render",
            "--n",
            "8",
            "--size",
            "16",
            "--elevation",
            "nan",
            "--out",
            "r",
        ],
        "--elevation NaN is not a finite number of degrees",
    ),
    case(
        "render --azimuth inf",
        &[
            "render",
            "--n",
            "8",
            "--size",
            "16",
            "--azimuth",
            "inf",
            "--out",
            "r",
        ],
        "--azimuth inf is not a finite number of degrees",
    ),
    case(
        "render --scene missing",
        &[
            "render",
            "--n",
            "8",
            "--size",
            "16",
            "--scene",
            "missing.obj",
            "--out",
            "r",
        ],
        "missing.obj: No such file or directory",
    ),
    with_file(
        "render --scene truncated",
        &[
            "render", "--n", "8", "--size", "16", "--scene", "m.obj", "--out", "r",
        ],
        &[("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 ")],
        "m.obj: line 4: a face needs at least 3 corners, found 2",
    ),
    with_file(
        "render --scene with NaN",
        &[
            "render", "--n", "8", "--size", "16", "--scene", "m.obj", "--out", "r",
        ],
        &[("m.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")],
        "m.obj: line 1: `nan` is not a finite number in `v`",
    ),
    with_file(
        "render --scene index 0",
        &[
            "render", "--n", "8", "--size", "16", "--scene", "m.obj", "--out", "r",
        ],
        &[("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")],
        "m.obj: line 4: vertex index 0 is out of range",
    ),
    with_file(
        "render --out onto a file",
        &["render", "--n", "8", "--size", "16", "--out", "r"],
        &[("r", "x")],
        "r: exists and is not an earlier output",
    ),
    case(
        "bench --runs 0",
        &["bench", "--n-max", "64", "--runs", "0"],
        "--runs must be at least 1",
    ),
    case(
        "bench --run-secs nan",
        &["bench", "--n-max", "64", "--run-secs", "nan"],
        "--run-secs must be a positive number of seconds",
    ),
    case(
        "bench --threads 0",
        &["bench", "--n-max", "64", "--threads", "0"],
        "--threads must be at least 1",
    ),
    case(
        "verify --threads 0",
        &["verify", "--exhaustive", "--n-max", "4", "--threads", "0"],
        "--threads must be at least 1",
    ),
    case(
        "bench --export-samples 0",
        &["bench", "--n-max", "64", "--export-samples", "0"],
        "--export-samples must be at least 1",
    ),
    case(
        "render --camera unknown",
        &["render", "--n", "8", "--camera", "fisheye", "--out", "r"],
        "unknown camera `fisheye`",
    ),
    case(
        "render --up unknown",
        &["render", "--n", "8", "--up", "w", "--out", "r"],
        "unknown axis `w`",
    ),
    case(
        "--seed negative",
        &["sim", "--seed", "-1", "--dump", "out.csv"],
        "unexpected argument '-1'",
    ),
    case(
        "sweep --count 0",
        &[
            "sweep",
            "--n-max",
            "64",
            "--param",
            "overflow=wrap",
            "--count",
            "0",
            "--csv",
            "out.csv",
        ],
        "--count must be at least 1",
    ),
    case(
        "sweep --count beyond the limit",
        &[
            "sweep",
            "--n-max",
            "64",
            "--param",
            "overflow=wrap",
            "--count",
            "2000000000",
        ],
        "--count 2000000000 is more than",
    ),
    case(
        "verify without --exhaustive",
        &["verify", "--n-max", "64"],
        "verify needs --exhaustive",
    ),
];

/// Makes `dir` immutable (`chattr +i`) and checks that root really cannot write there;
/// false where the file system or the tool does not allow it.
fn make_immutable(dir: &Path) -> bool {
    let ok = std::process::Command::new("chattr")
        .arg("+i")
        .arg(dir)
        .output()
        .is_ok_and(|o| o.status.success());
    ok && std::fs::write(dir.join("probe"), "x").is_err()
}

fn clear_immutable(dir: &Path) {
    let _ = std::process::Command::new("chattr")
        .arg("-i")
        .arg(dir)
        .status();
}

#[test]
fn bad_input_gives_one_error_line_a_failure_exit_and_no_file() {
    let dev_full = Path::new("/dev/full");
    let have_dev_full = cfg!(target_os = "linux") && dev_full.exists();
    let have_sysfs = cfg!(target_os = "linux") && Path::new("/sys/kernel").is_dir();
    let mut failures = Vec::new();
    let mut names = BTreeSet::new();
    let mut skipped = Vec::new();
    for c in CASES {
        assert!(names.insert(c.name), "duplicate case name `{}`", c.name);
        if c.args.contains(&"/dev/full") && !have_dev_full {
            continue;
        }
        if c.args.iter().any(|a| a.starts_with("/sys/")) && !have_sysfs {
            continue;
        }
        let dir = TempDir::new().unwrap();
        let mut immutable = Vec::new();
        for d in c.dirs {
            let (d, freeze) = match d.strip_prefix("+i:") {
                Some(d) => (d, true),
                None => (*d, false),
            };
            std::fs::create_dir(dir.path().join(d)).unwrap();
            if freeze {
                immutable.push(dir.path().join(d));
            }
        }
        for (path, text) in c.files {
            std::fs::write(dir.path().join(path), text).unwrap();
        }
        if !immutable.iter().all(|d| make_immutable(d)) {
            immutable.iter().for_each(|d| clear_immutable(d));
            eprintln!(
                "case `{}` skipped: `chattr +i` does not make a directory unwritable here",
                c.name
            );
            skipped.push(c.name);
            continue;
        }
        let before = listing(dir.path());

        let out = chebrdf()
            .args(c.args)
            .current_dir(dir.path())
            .timeout(std::time::Duration::from_secs(60))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let stdout = String::from_utf8_lossy(&out.stdout);
        let code = out.status.code();

        let mut why = Vec::new();
        if out.status.success() {
            why.push("exit status 0".to_string());
        }
        let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
        if errors.len() != 1 {
            why.push(format!("{} `error:` lines", errors.len()));
        }
        if code == Some(2) {
            // clap's usage errors: `error: ...`, then `Usage:` and `For more information`.
            for l in stderr.lines().filter(|l| !l.trim().is_empty()) {
                let ok = l.starts_with("error:")
                    || l.starts_with("Usage:")
                    || l.starts_with("For more information")
                    || l.trim_start().starts_with("tip:");
                if !ok {
                    why.push(format!("unexpected line from clap: `{l}`"));
                }
            }
        } else {
            // The program's own errors: exactly one line, exit status 1.
            if code != Some(1) {
                why.push(format!("exit status {code:?}, expected 1"));
            }
            if stderr.lines().count() != 1 {
                why.push(format!(
                    "{} stderr lines, expected 1",
                    stderr.lines().count()
                ));
            }
        }
        if !errors.first().is_some_and(|l| l.contains(c.expect)) {
            why.push(format!("the error does not contain `{}`", c.expect));
        }
        // No cause printed twice (`x: No such file: No such file`).
        if let Some(l) = errors.first() {
            let parts: Vec<&str> = l.split(": ").collect();
            if parts.windows(2).any(|w| w[0] == w[1]) {
                why.push("a part of the message is repeated".into());
            }
        }
        if stderr.contains("panicked") {
            why.push("panicked".into());
        }
        if !stdout.is_empty() {
            why.push(format!("stdout not empty: `{}`", stdout.trim_end()));
        }
        let after = listing(dir.path());
        immutable.iter().for_each(|d| clear_immutable(d));
        if after != before {
            let extra: Vec<_> = after.difference(&before).collect();
            let gone: Vec<_> = before.difference(&after).collect();
            why.push(format!("files left behind {extra:?}, removed {gone:?}"));
        }
        #[cfg(unix)]
        if have_dev_full && !is_char_device(dev_full) {
            panic!(
                "case `{}` replaced /dev/full by a regular file (a rename over a device)",
                c.name
            );
        }
        if !why.is_empty() {
            failures.push(format!(
                "case `{}` ({:?}): {}\n  stderr: {}",
                c.name,
                c.args,
                why.join("; "),
                stderr.trim_end().replace('\n', "\n          ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad-input cases failed:\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n")
    );
}
