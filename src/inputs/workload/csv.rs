//! Inputs CSV: [`read_csv`] / [`parse_csv`] read a user's float inputs with their header,
//! checking every field ([`CsvRows`] streams them a line at a time, for files of any size),
//! and [`csv_header`] / [`csv_fields`] write them (`--dump`) so that a
//! dumped workload reads back bit for bit.

use super::field::{check_field, parse_finite};
use super::{Sample, Shape};
use crate::device::config::{ArgMode, FrontEnd};
use crate::{Error, Result};
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

/// The CSV header for the mode (used by --dump and by tests).
pub fn csv_header(front: FrontEnd, arg: ArgMode) -> &'static str {
    match Shape::of(front, arg) {
        Shape::Blinn => "nx,ny,nz,hx,hy,hz,n",
        Shape::Phong => "nx,ny,nz,lx,ly,lz,vx,vy,vz,n",
        Shape::Core => "x,n",
    }
}

/// The sample's input fields as CSV text, in header order (f64 printed with `{}`, Rust's
/// shortest representation that parses back to the same bits; no trailing newline).
pub fn csv_fields(s: &Sample) -> String {
    let (floats, exp): (Vec<f64>, u32) = match *s {
        Sample::Blinn { n, h, exp } => ([n, h].concat(), exp),
        Sample::Phong { n, l, v, exp } => ([n, l, v].concat(), exp),
        Sample::Core { x, exp } => (vec![x], exp),
    };
    let mut out: Vec<String> = floats.iter().map(|v| format!("{v}")).collect();
    out.push(exp.to_string());
    out.join(",")
}

/// Reads a CSV of float inputs with a header line. Columns, exactly these names in this order
/// (see [`csv_header`]): blinn `nx,ny,nz,hx,hy,hz,n`, phong `nx,ny,nz,lx,ly,lz,vx,vy,vz,n`,
/// core (whatever the front end) `x,n`.
///
/// Whitespace around fields is allowed, and empty lines at the end; `#` comment lines, empty
/// lines before the last row, and a file with a header but no rows are errors. Values must be
/// finite; vector components within `[-2, 2)`, the input format's range (its largest code is
/// `2 - 1 LSB`: a component of 2 would only reach the device saturated); core `x` within
/// `[0, 2)` radians; `n` an
/// integer (`3` or `3.0`) in `1..=n_max`. Every error is `Error::Inputs` with the 1-based line
/// and a message naming the column or the problem.
pub fn read_csv(path: &Path, front: FrontEnd, arg: ArgMode, n_max: u32) -> Result<Vec<Sample>> {
    CsvRows::open(path, front, arg, n_max, None)?.collect()
}

/// Parses the text of an inputs CSV as [`read_csv`] does; `path` only names the file in
/// errors. The fuzz target calls this.
pub fn parse_csv(
    path: &Path,
    text: &str,
    front: FrontEnd,
    arg: ArgMode,
    n_max: u32,
) -> Result<Vec<Sample>> {
    CsvRows::new(path, text.as_bytes(), front, arg, n_max, None)?.collect()
}

/// The longest line read: the longest row of real inputs is a few hundred bytes, and a file
/// with no line breaks (`/dev/zero`, a binary) must not be read whole looking for one.
pub const MAX_LINE: usize = 1 << 20;

/// The rows of an inputs CSV, read one line at a time ([`read_csv`]'s rules and messages):
/// memory holds one line, whatever the file's size. The header is checked when the reader is
/// made; each row is checked as it is read, an error ending the rows. With a `limit`, no more
/// than that many rows are read (a file that never ends is read that far and no further).
pub struct CsvRows<R> {
    reader: R,
    path: PathBuf,
    shape: Shape,
    header: &'static str,
    columns: Vec<&'static str>,
    n_max: u32,
    /// Accept exponents outside `1..=n_max` (up to the `in_exp` port's range), for the
    /// device's defined out-of-range behaviour (`--out-of-range-n`).
    any_n: bool,
    /// The exponents the ROM holds (`--n-set`): a row's `n` must be one of them.
    n_set: Option<Vec<u32>>,
    limit: Option<u64>,
    /// The number of the last line read (1-based).
    line: usize,
    rows: u64,
    /// The first of the empty lines read since the last row: an error if a row follows.
    empty_since: Option<usize>,
    done: bool,
    buf: Vec<u8>,
}

impl CsvRows<BufReader<File>> {
    /// Opens `path` and checks its header.
    pub fn open(
        path: &Path,
        front: FrontEnd,
        arg: ArgMode,
        n_max: u32,
        limit: Option<u64>,
    ) -> Result<Self> {
        let f = File::open(path).map_err(|e| Error::io(path, e))?;
        CsvRows::new(path, BufReader::new(f), front, arg, n_max, limit)
    }
}

impl<R: BufRead> CsvRows<R> {
    /// Also accept exponents outside `1..=n_max`, up to the `in_exp` port's range.
    pub fn out_of_range_n(mut self, yes: bool) -> Self {
        self.any_n = yes;
        self
    }

    /// Accept only the exponents of `set` (a unit built with `--n-set`); with
    /// [`CsvRows::out_of_range_n`], any other integer exponent too (the device gets the
    /// first index past the set, which reads the zero word).
    pub fn n_set(mut self, set: Option<Vec<u32>>) -> Self {
        self.n_set = set;
        self
    }

    /// Reads and checks the header from `reader`; `path` names the file in errors.
    pub fn new(
        path: &Path,
        reader: R,
        front: FrontEnd,
        arg: ArgMode,
        n_max: u32,
        limit: Option<u64>,
    ) -> Result<Self> {
        let header = csv_header(front, arg);
        let mut rows = CsvRows {
            reader,
            path: path.to_path_buf(),
            shape: Shape::of(front, arg),
            header,
            columns: header.split(',').collect(),
            n_max,
            any_n: false,
            n_set: None,
            limit,
            line: 0,
            rows: 0,
            empty_since: None,
            done: false,
            buf: Vec::new(),
        };
        let first: String = rows.next_line()?.unwrap_or_default();
        // Only blank lines (or none): the file is empty. A blank first line followed by
        // something is a header that does not match.
        if first.trim().is_empty() {
            let mut more = false;
            while let Some(l) = rows.next_line()? {
                if !l.trim().is_empty() {
                    more = true;
                    break;
                }
            }
            if !more {
                return Err(rows.err(
                    1,
                    format!("the file is empty: expected the header `{header}`"),
                ));
            }
        }
        let got: Vec<&str> = first.split(',').map(str::trim).collect();
        if got != rows.columns {
            let columns = &rows.columns;
            let detail = match columns.iter().zip(&got).position(|(a, b)| a != b) {
                Some(i) => format!(
                    "column {} is `{}`, expected `{}`",
                    i + 1,
                    got[i],
                    columns[i]
                ),
                None => format!("{} columns, expected {}", got.len(), columns.len()),
            };
            return Err(rows.err(
                1,
                format!(
                    "header `{}` does not match ({detail}): expected `{header}` for {}",
                    first.trim(),
                    mode_name(front, arg)
                ),
            ));
        }
        Ok(rows)
    }

    /// The number of the last line read.
    pub fn line(&self) -> usize {
        self.line
    }

    fn err(&self, line: usize, msg: String) -> Error {
        Error::Inputs {
            path: self.path.clone(),
            line,
            msg,
        }
    }

    /// The next line without its line break (a BOM stripped from the first), `None` at the
    /// end of the file.
    fn next_line(&mut self) -> Result<Option<String>> {
        self.buf.clear();
        let n = (&mut self.reader)
            .take(MAX_LINE as u64 + 1)
            .read_until(b'\n', &mut self.buf)
            .map_err(|e| Error::io(&self.path, e))?;
        if n == 0 {
            return Ok(None);
        }
        self.line += 1;
        if self.buf.last() == Some(&b'\n') {
            self.buf.pop();
        } else if self.buf.len() > MAX_LINE {
            return Err(self.err(
                self.line,
                format!(
                    "the line is longer than {MAX_LINE} bytes, which no inputs row is (is this a CSV?)"
                ),
            ));
        }
        let text = std::str::from_utf8(&self.buf).map_err(|_| {
            // The message `read_to_string` gave when the file was read whole.
            Error::io(
                &self.path,
                std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    "stream did not contain valid UTF-8",
                ),
            )
        })?;
        let text = if self.line == 1 {
            text.strip_prefix('\u{feff}').unwrap_or(text)
        } else {
            text
        };
        Ok(Some(text.strip_suffix('\r').unwrap_or(text).to_string()))
    }

    /// The next row, `None` after the last (or the limit).
    fn next_row(&mut self) -> Result<Option<Sample>> {
        if self.limit.is_some_and(|l| self.rows >= l) {
            return Ok(None);
        }
        loop {
            let Some(raw) = self.next_line()? else {
                if self.rows == 0 {
                    return Err(self.err(
                        2,
                        format!("no data rows after the header `{}`", self.header),
                    ));
                }
                return Ok(None);
            };
            let row = raw.trim();
            if row.is_empty() {
                self.empty_since.get_or_insert(self.line);
                continue;
            }
            if let Some(line) = self.empty_since {
                return Err(self.err(
                    line,
                    "empty line (empty lines are allowed only at the end of the file)".into(),
                ));
            }
            let s = self.parse_row(self.line, row)?;
            self.rows += 1;
            return Ok(Some(s));
        }
    }

    fn parse_row(&self, line: usize, row: &str) -> Result<Sample> {
        let columns = &self.columns;
        if row.starts_with('#') {
            return Err(self.err(line, "comment lines (`#`) are not allowed".into()));
        }
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        if fields.len() != columns.len() {
            return Err(self.err(
                line,
                format!(
                    "{} fields, expected {} (`{}`)",
                    fields.len(),
                    columns.len(),
                    self.header
                ),
            ));
        }
        let mut values = Vec::with_capacity(fields.len());
        for (&col, &field) in columns.iter().zip(&fields) {
            let v =
                parse_finite(field).map_err(|m| self.err(line, format!("column `{col}`: {m}")))?;
            let range = check_field(col, v, self.n_max, self.n_set.as_deref(), self.any_n);
            range.map_err(|m| self.err(line, format!("column `{col}`: `{field}` {m}")))?;
            values.push(v);
        }
        let exp = values[values.len() - 1] as u32;
        let vec3 = |k: usize| [values[k], values[k + 1], values[k + 2]];
        Ok(match self.shape {
            Shape::Blinn => Sample::Blinn {
                n: vec3(0),
                h: vec3(3),
                exp,
            },
            Shape::Phong => Sample::Phong {
                n: vec3(0),
                l: vec3(3),
                v: vec3(6),
                exp,
            },
            Shape::Core => Sample::Core { x: values[0], exp },
        })
    }
}

impl<R: BufRead> Iterator for CsvRows<R> {
    type Item = Result<Sample>;

    /// The next row or the error that ends the rows.
    fn next(&mut self) -> Option<Result<Sample>> {
        if self.done {
            return None;
        }
        match self.next_row() {
            Ok(Some(s)) => Some(Ok(s)),
            Ok(None) => {
                self.done = true;
                None
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}

fn mode_name(front: FrontEnd, arg: ArgMode) -> String {
    match arg {
        ArgMode::Core => "core mode".into(),
        _ => format!("the {front} front end"),
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{MODES, take};
    use super::super::{Workload, hard_cases};
    use super::*;
    use std::io::Write;
    fn write(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        f.write_all(text.as_bytes()).unwrap();
        f.flush().unwrap();
        f
    }

    #[test]
    fn read_csv_round_trips_csv_fields() {
        for (front, arg) in MODES {
            let len = hard_cases(front, arg, 1000).len();
            let mut samples = take(Workload::Hard, front, arg, 1000, 2, 2 * len);
            samples.extend(take(Workload::Random, front, arg, 1000, 2, 500));
            samples.extend(take(Workload::Sphere, front, arg, 1000, 2, 50));
            let mut text = format!("{}\n", csv_header(front, arg));
            for s in &samples {
                text += &csv_fields(s);
                text += "\n";
            }
            text += "\n  \n";
            let f = write(&text);
            // The hard workload's n = 0 and n_max + 1 rows need the out-of-range reading.
            let back = CsvRows::open(f.path(), front, arg, 1000, None)
                .unwrap()
                .out_of_range_n(true)
                .collect::<Result<Vec<_>>>()
                .unwrap();
            assert!(
                read_csv(f.path(), front, arg, 1000).is_err(),
                "n = 0 refused by default"
            );
            assert_eq!(back.len(), samples.len());
            // Bit for bit, signed zeros included.
            for (a, b) in samples.iter().zip(&back) {
                assert_eq!(csv_fields(a), csv_fields(b));
                assert_eq!(a, b);
            }
        }
    }

    #[test]
    fn read_csv_accepts_whitespace_and_integral_floats() {
        let f = write(" x , n \n 0.5 ,\t3\n1.0,4.0\r\n");
        let got = read_csv(f.path(), FrontEnd::Phong, ArgMode::Core, 10).unwrap();
        assert_eq!(
            got,
            vec![
                Sample::Core { x: 0.5, exp: 3 },
                Sample::Core { x: 1.0, exp: 4 }
            ]
        );
    }

    fn read_err(text: &str, front: FrontEnd, arg: ArgMode) -> (usize, String) {
        let f = write(text);
        match read_csv(f.path(), front, arg, 1000) {
            Err(Error::Inputs { line, msg, .. }) => {
                let shown = Error::Inputs {
                    path: f.path().into(),
                    line,
                    msg: msg.clone(),
                }
                .to_string();
                assert!(shown.contains(&format!("line {line}")), "{shown}");
                (line, msg)
            }
            other => panic!("{text:?}: expected an inputs error, got {other:?}"),
        }
    }

    #[test]
    fn read_csv_rejects_bad_files() {
        let bh = "nx,ny,nz,hx,hy,hz,n\n";
        let ok = "0,0,1,0,0,1,5\n";
        let cases: &[(String, usize, &[&str])] = &[
            (String::new(), 1, &["empty", "nx,ny,nz,hx,hy,hz,n"]),
            ("\n\n".into(), 1, &["empty"]),
            (
                "nx,ny,nz,lx,ly,lz,n\n0,0,1,0,0,1,5\n".into(),
                1,
                &["column 4 is `lx`, expected `hx`", bh.trim()],
            ),
            (
                "0,0,1,0,0,1,5\n".into(),
                1,
                &["header", "expected `nx,ny,nz,hx,hy,hz,n`"],
            ),
            ("nx,ny,nz,hx,hy,hz\n".into(), 1, &["6 columns, expected 7"]),
            (bh.into(), 2, &["no data rows"]),
            (
                format!("{bh}{ok}nan,0,1,0,0,1,5\n"),
                3,
                &["`nx`", "not finite"],
            ),
            (
                format!("{bh}{ok}{ok}0,0,1,0,inf,1,5\n"),
                4,
                &["`hy`", "not finite"],
            ),
            (
                format!("{bh}0,0,1,0,0,-infinity,5\n"),
                2,
                &["`hz`", "not finite"],
            ),
            (
                format!("{bh}0,0,1,0,0,1,0\n"),
                2,
                &["`n`", "outside 1..=1000"],
            ),
            (
                format!("{bh}0,0,1,0,0,1,1001\n"),
                2,
                &["`n`", "outside 1..=1000"],
            ),
            (
                format!("{bh}0,0,1,0,0,1,2.5\n"),
                2,
                &["`n`", "not an integer"],
            ),
            (format!("{bh}0,0,1,0,0,1,nan\n"), 2, &["`n`", "not finite"]),
            (
                format!("{bh}{ok}0,0,1,0,0,1\n"),
                3,
                &["6 fields, expected 7"],
            ),
            (
                format!("{bh}0,0,1,0,0,1,5,6\n"),
                2,
                &["8 fields, expected 7"],
            ),
            (
                format!("{bh}0,zero,1,0,0,1,5\n"),
                2,
                &["`ny`", "`zero` is not a number"],
            ),
            (format!("{bh}0,,1,0,0,1,5\n"), 2, &["`ny`", "not a number"]),
            (
                format!("{bh}0,0,2.5,0,0,1,5\n"),
                2,
                &["`nz`", "outside [-2, 2)"],
            ),
            (
                format!("{bh}0,0,1,-2.000001,0,1,5\n"),
                2,
                &["`hx`", "outside [-2, 2)"],
            ),
            (format!("{bh}# a comment\n{ok}"), 2, &["comment"]),
            (format!("{bh}{ok}\n{ok}"), 3, &["empty line"]),
        ];
        for (text, line, needles) in cases {
            let (got_line, msg) = read_err(text, FrontEnd::Blinn, ArgMode::Angle);
            assert_eq!(got_line, *line, "{text:?}: {msg}");
            for needle in *needles {
                assert!(msg.contains(needle), "{text:?}: `{msg}` lacks `{needle}`");
            }
        }
        // Core mode: x in [0, 2) radians.
        for (row, needle) in [
            ("2,5", "outside [0, 2)"),
            ("-0.001,5", "outside [0, 2)"),
            ("1,0", "`n`"),
        ] {
            let (line, msg) = read_err(
                &format!("x,n\n0,1\n{row}\n"),
                FrontEnd::Blinn,
                ArgMode::Core,
            );
            assert_eq!(line, 3);
            assert!(msg.contains(needle) && msg.contains('`'), "{msg}");
        }
        // The front end's header is not accepted in core mode, nor the other front end's.
        let (_, msg) = read_err(&format!("{bh}{ok}"), FrontEnd::Blinn, ArgMode::Core);
        assert!(msg.contains("expected `x,n`"), "{msg}");
        let (_, msg) = read_err(&format!("{bh}{ok}"), FrontEnd::Phong, ArgMode::Angle);
        assert!(msg.contains("nx,ny,nz,lx,ly,lz,vx,vy,vz,n"), "{msg}");
        // Edges that are allowed: -2, the largest value below 2, and n = n_max; 2 itself is
        // past the input format's range [-2, 2).
        let (_, msg) = read_err(
            &format!("{bh}0,0,2,0,0,1,5\n"),
            FrontEnd::Blinn,
            ArgMode::Angle,
        );
        assert!(
            msg.contains("`nz`") && msg.contains("outside [-2, 2)"),
            "{msg}"
        );
        let f = write(&format!("{bh}-2,0,1.9999999999999998,0,0,1,1000\n"));
        assert_eq!(
            read_csv(f.path(), FrontEnd::Blinn, ArgMode::Angle, 1000)
                .unwrap()
                .len(),
            1
        );
    }

    #[test]
    fn read_csv_reports_a_missing_file_as_io() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("none.csv");
        assert!(matches!(
            read_csv(&missing, FrontEnd::Blinn, ArgMode::Angle, 10),
            Err(Error::Io { .. })
        ));
    }
}
