//! A waveform recorder: named signals of fixed widths, sampled once per clock cycle, written
//! as a VCD file (with the `vcd` crate) that GTKWave opens. Generic: it knows signals and
//! cycles, nothing about the device.
//!
//! Each cycle is two timestamps, `clk` high at `10 k` and low at `10 k + 5` (ns), so the
//! values sampled at a cycle appear while the clock is high, as they do in the RTL testbench.

use std::io::Write;
use vcd::{IdCode, TimescaleUnit, Value};

/// A VCD being written to `W`.
pub struct Waveform<W: Write> {
    w: vcd::Writer<W>,
    clk: IdCode,
    ids: Vec<(IdCode, u32)>,
    last: Vec<Option<u64>>,
    cycle: u64,
}

impl<W: Write> Waveform<W> {
    /// Declares `signals` (name, width) under `scope`, plus `clk`.
    pub fn new(out: W, scope: &str, signals: &[(String, u32)]) -> std::io::Result<Self> {
        let mut w = vcd::Writer::new(out);
        w.timescale(1, TimescaleUnit::NS)?;
        w.add_module(scope)?;
        let clk = w.add_wire(1, "clk")?;
        let mut ids = Vec::with_capacity(signals.len());
        for (name, width) in signals {
            ids.push((w.add_wire(*width, name)?, *width));
        }
        w.upscope()?;
        w.enddefinitions()?;
        Ok(Waveform {
            w,
            clk,
            last: vec![None; ids.len()],
            ids,
            cycle: 0,
        })
    }

    /// Records one cycle's values, in the order the signals were declared (two's complement
    /// bit patterns, truncated to each signal's width).
    pub fn sample(&mut self, values: &[u64]) -> std::io::Result<()> {
        self.w.timestamp(self.cycle * 10)?;
        self.w.change_scalar(self.clk, Value::V1)?;
        for (i, (&(id, width), &v)) in self.ids.iter().zip(values).enumerate() {
            let v = if width >= 64 {
                v
            } else {
                v & ((1u64 << width) - 1)
            };
            if self.last[i] != Some(v) {
                self.last[i] = Some(v);
                if width == 1 {
                    self.w.change_scalar(id, v == 1)?;
                } else {
                    let bits = (0..width).rev().map(|b| Value::from((v >> b) & 1 == 1));
                    self.w.change_vector(id, bits)?;
                }
            }
        }
        self.w.timestamp(self.cycle * 10 + 5)?;
        self.w.change_scalar(self.clk, Value::V0)?;
        self.cycle += 1;
        Ok(())
    }

    /// Writes the final timestamp and flushes (pass `&mut writer` to keep the writer).
    pub fn finish(mut self) -> std::io::Result<()> {
        self.w.timestamp(self.cycle * 10)?;
        self.w.flush()
    }
}
