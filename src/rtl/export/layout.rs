//! The packed words of the `$readmemh` files: a [`Layout`] of fields, most significant
//! first, for `stim.hex`, `expect.hex` and `rom.hex`, and the field values of one cycle or
//! one ROM word. Pure functions of the design and the records, apart from the run.

use crate::device::blocks::angle_unit;
use crate::device::blocks::coeff_rom::Rom;
use crate::device::blocks::seg_table::{SegLayout, SegTable};
use crate::device::design::Design;
use crate::device::formats::PaperFormats;
use crate::device::units::{Back, Paper};
use crate::hw::fixed_point::Format;
use crate::models::cycle::{self, CycleRecord};
use serde::{Deserialize, Serialize};

/// One field of a packed word.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Field {
    pub name: String,
    pub width: u32,
    /// Bit position of the field's least significant bit in the word (bit 0 = last field).
    pub lsb: u32,
    pub signed: bool,
    pub int_bits: u32,
    pub frac_bits: u32,
}

/// A packed word: fields most significant first, written as `hex_digits` hex digits
/// (the word zero-extended to a multiple of 4 bits).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Layout {
    pub width: u32,
    pub hex_digits: u32,
    pub fields: Vec<Field>,
}

impl Layout {
    /// Lays `fields` out most significant first.
    pub fn new(fields: &[(&str, Format)]) -> Layout {
        let width: u32 = fields.iter().map(|(_, f)| f.width()).sum();
        let mut pos = width;
        let fields = fields
            .iter()
            .map(|(name, f)| {
                pos -= f.width();
                Field {
                    name: name.to_string(),
                    width: f.width(),
                    lsb: pos,
                    signed: f.signed,
                    int_bits: f.int_bits,
                    frac_bits: f.frac_bits,
                }
            })
            .collect();
        Layout {
            width,
            hex_digits: width.div_ceil(4).max(1),
            fields,
        }
    }

    pub fn field(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// Appends the word of `values` (bit patterns, one per field, truncated to the field's
    /// width) as hex digits and a newline.
    ///
    /// The word is assembled in 64-bit limbs, a shift and an OR per field, and written eight
    /// digits at a time ([`hex8`]), by a [`Packer`] (the export compiles one per layout and
    /// calls it directly): the export writes one such line per cycle per file, so
    /// this is its inner loop (the bit-by-bit [`Layout::push_hex_bitwise`] it replaces made
    /// the export slower than Verilator). Words wider than [`WORD_LIMBS`] limbs, or fields
    /// wider than 64 bits, take the bit-by-bit path; both give the same bytes (tests/export.rs
    /// compares them on random words of every layout of several configurations).
    pub fn push_hex(&self, values: &[u64], out: &mut Vec<u8>) {
        match Packer::new(self) {
            Some(p) => p.push_hex(values, out),
            None => self.push_hex_bitwise(values, out),
        }
    }

    /// The original formatter, one bit at a time: the specification [`Layout::push_hex`]
    /// is tested against, and its path for words it does not pack in limbs.
    pub fn push_hex_bitwise(&self, values: &[u64], out: &mut Vec<u8>) {
        debug_assert_eq!(values.len(), self.fields.len());
        let n = self.hex_digits as usize;
        let start = out.len();
        out.resize(start + n, 0);
        let digits = &mut out[start..];
        for (f, &v) in self.fields.iter().zip(values) {
            for i in 0..f.width {
                if (v >> i) & 1 == 1 {
                    let bit = f.lsb + i;
                    digits[n - 1 - (bit / 4) as usize] |= 1 << (bit % 4);
                }
            }
        }
        for d in digits.iter_mut() {
            *d = HEX_DIGITS[*d as usize];
        }
        out.push(b'\n');
    }
}

/// A [`Layout`] compiled for [`Layout::push_hex`]'s fast path (what the export formats
/// every cycle): each field's limb, shift and mask, the limbs and digits of the line. A
/// field that straddles two limbs puts its high bits into the next with `(v >> 1) >> (63 -
/// sh)`, which is 0 for one that does not (so no branch, and no shift by 64).
#[derive(Clone, Debug)]
pub struct Packer {
    fields: Vec<(usize, u32, u64)>,
    limbs: usize,
    digits: usize,
}

impl Packer {
    /// The packer of `l`, or `None` where `push_hex` takes the bit-by-bit path.
    pub fn new(l: &Layout) -> Option<Packer> {
        let n = l.hex_digits as usize;
        if n > WORD_LIMBS * 16 || l.fields.iter().any(|f| f.width > 64) {
            return None;
        }
        let fields = l
            .fields
            .iter()
            .map(|f| ((f.lsb / 64) as usize, f.lsb % 64, low_mask(f.width)))
            .collect();
        Some(Packer {
            fields,
            limbs: n.div_ceil(16),
            digits: n,
        })
    }

    /// [`Layout::push_hex`] of the layout this packer was made from.
    #[inline]
    pub fn push_hex(&self, values: &[u64], out: &mut Vec<u8>) {
        debug_assert_eq!(values.len(), self.fields.len());
        let mut w = [0u64; WORD_LIMBS + 1];
        for (&(limb, sh, mask), &v) in self.fields.iter().zip(values) {
            let v = v & mask;
            w[limb] |= v << sh;
            w[limb + 1] |= (v >> 1) >> (63 - sh);
        }
        // Each limb's 16 digits, most significant limb first, then the line's last digits.
        let mut line = [0u8; WORD_LIMBS * 16 + 1];
        for (k, limb) in w[..self.limbs].iter().enumerate() {
            let at = (WORD_LIMBS - 1 - k) * 16;
            line[at..at + 8].copy_from_slice(&hex8((limb >> 32) as u32));
            line[at + 8..at + 16].copy_from_slice(&hex8(*limb as u32));
        }
        line[WORD_LIMBS * 16] = b'\n';
        out.extend_from_slice(&line[WORD_LIMBS * 16 - self.digits..]);
    }
}

/// Limbs of the word [`Layout::push_hex`] packs (256 bits: a Phong `stim.hex` line with
/// 16-bit components is under 160).
pub const WORD_LIMBS: usize = 4;

const HEX_DIGITS: &[u8; 16] = b"0123456789abcdef";

/// The eight hex digits of `v`, most significant first, lower case: the nibbles spread one
/// to a byte of a `u64` (nibble k in byte k), then each byte made ASCII at once, `'0' + d`,
/// plus 39 where `d > 9` (`d + 6` carries into bit 4 exactly then; no byte overflows).
/// Twelve operations for eight digits, where a table look-up per pair of digits took about
/// a thousand instructions a cycle for the two lines of the export.
#[inline(always)]
fn hex8(v: u32) -> [u8; 8] {
    let mut x = v as u64;
    x = (x | (x << 16)) & 0x0000_ffff_0000_ffff;
    x = (x | (x << 8)) & 0x00ff_00ff_00ff_00ff;
    x = (x | (x << 4)) & 0x0f0f_0f0f_0f0f_0f0f;
    let letters = ((x + 0x0606_0606_0606_0606) >> 4) & 0x0101_0101_0101_0101;
    (x + 0x3030_3030_3030_3030 + letters * 39).to_be_bytes()
}

/// The low `w` bits set (all of them from 64 on).
fn low_mask(w: u32) -> u64 {
    if w >= 64 { !0 } else { (1u64 << w) - 1 }
}

const BIT: Format = Format::unsigned(1, 0);

/// `stim.hex`: `rst`, `ce`, `in_valid`, `in_exp`, then the vector components in the port
/// order of [`cycle::signals`] (`in_n_x`, ... ) or `in_x` in core mode.
pub fn stim_layout(d: &Design) -> Layout {
    let mut names: Vec<(String, Format)> = vec![
        ("rst".into(), BIT),
        ("ce".into(), BIT),
        ("in_valid".into(), BIT),
        ("in_exp".into(), Format::unsigned(d.w_n(), 0)),
    ];
    for v in cycle::input_vectors(d) {
        for c in ["x", "y", "z"] {
            names.push((format!("in_{v}_{c}"), d.fmt.vin));
        }
    }
    if let Some(x) = d.x_port() {
        names.push(("in_x".into(), x));
    }
    let refs: Vec<(&str, Format)> = names.iter().map(|(n, f)| (n.as_str(), *f)).collect();
    Layout::new(&refs)
}

/// `expect.hex`: `in_ready`, `out_valid`, `out`.
pub fn expect_layout(d: &Design) -> Layout {
    Layout::new(&[("in_ready", BIT), ("out_valid", BIT), ("out", d.fmt.out)])
}

/// The paper unit's part of a set: its formats, its ROM's word layout and the angle
/// constants (what only a paper set's params.vh and manifest carry).
pub(super) struct PaperPart {
    pub fmt: PaperFormats,
    pub rom: Layout,
    pub reflected: bool,
    pub k: (i64, i64),
}

impl PaperPart {
    /// The paper unit's part of `d`; `None` for a design of another unit.
    pub fn of(d: &Design) -> Option<PaperPart> {
        let p = d.back.paper()?;
        Some(PaperPart {
            fmt: p.fmt,
            rom: rom_layout(&p.rom),
            reflected: p.rom.reflected,
            k: angle_unit::constants(p.fmt.k),
        })
    }
}

/// The format of the `in_x` port as the vector files and the testbench declare it: the
/// paper unit's argument `x`, or, in a unit without an argument port (explog), the angle
/// format at `w_x` that the port has always had there (it is tied off and never read).
pub fn in_x_format(d: &Design) -> Format {
    match &d.back {
        Back::Paper(p) => p.fmt.x,
        Back::Explog(_) => Format::unsigned(1, d.w.w_x - 1),
    }
}

/// `rom.hex`: the word layout of [`crate::device::blocks::coeff_rom::Rom::pack`].
pub fn rom_layout(r: &Rom) -> Layout {
    Layout::new(&[
        ("a", r.ab),
        ("b", r.ab),
        ("c", r.c),
        ("e", r.e),
        ("x_cut", r.x),
    ])
}

/// The field values of a cycle's `stim.hex` line.
pub fn stim_values(d: &Design, r: &CycleRecord) -> Vec<u64> {
    let (v, k) = stim_values_into(d, r);
    v[..k].to_vec()
}

/// The most fields of a `stim.hex` line: four control fields, three vectors, `in_x`.
pub const STIM_FIELDS_MAX: usize = 4 + 9 + 1;

/// [`stim_values`] into a fixed array (the values and their count), so that the export
/// does not allocate per cycle.
pub fn stim_values_into(d: &Design, r: &CycleRecord) -> ([u64; STIM_FIELDS_MAX], usize) {
    let mut v = [0u64; STIM_FIELDS_MAX];
    v[..4].copy_from_slice(&[
        r.reset as u64,
        r.ce as u64,
        r.in_valid as u64,
        r.input.n as u64,
    ]);
    let mut k = 4;
    for i in 0..cycle::input_vectors(d).len() {
        for c in 0..3 {
            v[k] = d.fmt.vin.to_bits(r.input.v[i][c]);
            k += 1;
        }
    }
    if let Some(x) = d.x_port() {
        v[k] = x.to_bits(r.input.x);
        k += 1;
    }
    (v, k)
}

/// The field values of a cycle's `expect.hex` line.
pub fn expect_values(r: &CycleRecord) -> Vec<u64> {
    expect_array(r).to_vec()
}

/// [`expect_values`] without the allocation.
pub fn expect_array(r: &CycleRecord) -> [u64; 3] {
    [r.in_ready as u64, r.out_valid as u64, r.out as u64]
}

/// `rom.hex`: one word per n = 1..=n_max, the bits of `Rom::pack` (A first).
pub fn rom_hex(p: &Paper) -> Vec<u8> {
    let layout = rom_layout(&p.rom);
    let mut out = Vec::new();
    for w in &p.rom.words {
        let bits = p.rom.pack(w);
        // The packed bit vector, MSB first, back into one value per field.
        let mut pos = 0usize;
        let values: Vec<u64> = layout
            .fields
            .iter()
            .map(|f| {
                let mut v = 0u64;
                for b in &bits[pos..pos + f.width as usize] {
                    v = (v << 1) | *b as u64;
                }
                pos += f.width as usize;
                v
            })
            .collect();
        layout.push_hex(&values, &mut out);
    }
    out
}

/// `log_rom.hex`, `exp_rom.hex` (explog): one word `a | b | c` per segment, each field a
/// two's complement integer code on the table's grid (`2^-fc`), as wide as `SegLayout`
/// stores it.
pub fn seg_layout(l: &SegLayout) -> Layout {
    Layout::new(&[
        ("a", Format::signed(l.w_a - 1, 0)),
        ("b", Format::signed(l.w_b - 1, 0)),
        ("c", Format::signed(l.w_c - 1, 0)),
    ])
}

/// A segment table's words, segment 0 first.
pub fn seg_hex(t: &SegTable) -> Vec<u8> {
    let layout = seg_layout(&t.layout);
    let mut out = Vec::new();
    for w in &t.words {
        let values: Vec<u64> = layout
            .fields
            .iter()
            .zip(w)
            .map(|(f, &v)| (v as u64) & ((1u64 << f.width) - 1))
            .collect();
        layout.push_hex(&values, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {

    #[test]
    fn hex8_is_the_lower_case_hex_of_every_nibble_pattern() {
        let mut x = 0x0123_4567u32;
        for v in [
            0,
            1,
            9,
            10,
            15,
            16,
            0x9a9a_9a9a,
            0xffff_ffff,
            0xdead_beef,
            0x8000_0000,
        ] {
            assert_eq!(hex8(v), *format!("{v:08x}").as_bytes(), "{v:#x}");
        }
        for _ in 0..10_000 {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            assert_eq!(hex8(x), *format!("{x:08x}").as_bytes());
        }
    }

    use super::*;

    #[test]
    fn layout_packs_fields_msb_first_and_pads_to_hex_digits() {
        let l = Layout::new(&[
            ("a", Format::unsigned(1, 0)),
            ("b", Format::signed(1, 2)),
            ("c", Format::unsigned(0, 2)),
        ]);
        assert_eq!(l.width, 7);
        assert_eq!(l.hex_digits, 2);
        assert_eq!(l.field("b").unwrap().lsb, 2);
        let mut out = Vec::new();
        // a=1, b=-1 (0b1111 in 4 bits), c=0b10 -> 1 1111 10 = 0x7e
        l.push_hex(&[1, Format::signed(1, 2).to_bits(-1), 2], &mut out);
        assert_eq!(out, b"7e\n");
    }
}
