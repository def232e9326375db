//! The run of an export: the options, the cycle-accurate model driven over the samples with
//! its traffic (bubbles, stalls, resets), the lines of `stim.hex` and `expect.hex` streamed
//! into the staged directory, the counts, and the one-line summary the CLI prints.

use super::drive::{self, Driven, note_sample};
use super::layout::{
    Layout, Packer, expect_array, expect_layout, rom_hex, rom_layout, seg_hex, seg_layout,
    stim_layout, stim_values_into,
};
use super::manifest::Manifest;
use super::params::params_vh;
use super::set::{Counts, FileInfo, MidReset, Options, Summary};
use super::staged::{StagedDir, StagedFile};
use super::{
    EXP_ROM_HEX, EXPECT_HEX, ExportError, LOG_ROM_HEX, MANIFEST, PARAMS_VH, ROM_HEX, Result,
    STIM_HEX, check_destination, io,
};
use crate::device::datapath::Input;
use crate::device::design::Design;
use crate::device::units::Back;
use crate::hw::waveform::Waveform;
use crate::inputs::workload::Sample;
use crate::io::output::AtomicFile;
use crate::models::cycle::{self, CycleRecord, Driver, Traffic};
use crate::models::fast::FastOut;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::mpsc::{Receiver, SyncSender};
use std::thread::JoinHandle;

/// Runs the cycle-accurate model on `opts.samples` and writes the vector set to `out`.
pub fn export(d: &Design, opts: &Options, out: &Path) -> Result<Summary> {
    check_destination(out, opts.force)?;
    let stage = StagedDir::new(out)?;

    let (samples_total, iter) =
        opts.samples
            .open_set(d.cfg.model, d.cfg.arg, d.cfg.n_max, d.cfg.n_set.as_deref())?;
    // The directed samples follow the others under the same traffic, and the mid-run
    // reset stays where the others alone put it: the cycles before the directed part are
    // those of the same export without it.
    let directed = if opts.directed {
        super::directed::samples(d)
    } else {
        Vec::new()
    };
    let directed_count = directed.len() as u64;
    let iter: Box<dyn Iterator<Item = Sample> + Send + '_> = if directed.is_empty() {
        iter
    } else {
        Box::new(iter.chain(directed))
    };
    let ii = crate::hw::clock::initiation_interval(&d) as u64;
    let mut traffic = Traffic::random(opts.seed);
    traffic.mid_reset_at = match opts.mid_reset {
        MidReset::Off => None,
        MidReset::Auto => Some(traffic.reset_cycles + ii * samples_total / 3),
        MidReset::At(c) => Some(c),
    };

    let mut lines = Lines::new(d, &stage)?;
    // Without a waveform only the ports are recorded: the fast models (see `drive`). The
    // waveform needs every stage register, which only the reference pipeline has.
    let mut vcd_file = match &opts.vcd {
        Some(p) => Some((AtomicFile::create(p)?, p)),
        None => None,
    };
    let driven = match vcd_file.as_mut() {
        // The ports from the fast models (TimingPipe over the fast bit-true model's codes).
        None => drive::drive(d, iter, traffic, |rec| lines.record(rec))?,
        Some((f, p)) => {
            let mut wave =
                Waveform::new(f.writer(), "brdf_unit", &cycle::signals(d)).map_err(io(p))?;
            let r = drive_reference(d, iter, traffic, &mut lines, &mut wave, p)?;
            wave.finish().map_err(io(p))?;
            r
        }
    };
    let Driven {
        mut counts,
        port_err,
        mismatches: mism,
        compared,
        flushed,
        cycles,
        conflicts,
    } = driven;
    if let Some(e) = port_err {
        return Err(e);
    }
    let lost = counts.samples.saturating_sub(compared + flushed);
    if mism != 0 || lost != 0 || conflicts != 0 {
        return Err(ExportError::ModelDisagrees {
            mismatches: mism,
            lost,
            conflicts,
        });
    }
    counts.cycles = cycles;
    counts.outputs = compared;
    counts.flushed_by_reset = flushed;
    let (stim_info, expect_info) = lines.finish(&mut counts)?;

    let mut files = BTreeMap::new();
    files.insert(STIM_HEX.to_string(), stim_info);
    files.insert(EXPECT_HEX.to_string(), expect_info);
    match &d.back {
        // The explog unit has no per-n ROM: its two segment tables instead.
        Back::Explog(x) => {
            for (name, t) in [(LOG_ROM_HEX, &x.log.table), (EXP_ROM_HEX, &x.exp.table)] {
                let info = stage.write(name, &seg_hex(t), Some(seg_layout(&t.layout)))?;
                files.insert(name.to_string(), info);
            }
        }
        Back::Paper(p) => {
            files.insert(
                ROM_HEX.to_string(),
                stage.write(ROM_HEX, &rom_hex(p), Some(rom_layout(&p.rom)))?,
            );
        }
    }
    files.insert(
        PARAMS_VH.to_string(),
        stage.write(PARAMS_VH, params_vh(d, &counts).as_bytes(), None)?,
    );

    let summary = Summary {
        dir: out.to_path_buf(),
        latency: d.latency(),
        interval: ii as usize,
        mid_reset_at: traffic.mid_reset_at,
        counts,
        files,
    };
    let mut manifest = Manifest::new(d, opts, &traffic, &summary);
    manifest.directed = opts.directed.then_some(directed_count);
    let manifest = manifest.to_json();
    stage.write(MANIFEST, &manifest, None)?;

    stage.commit(opts.force)?;
    if let Some((f, _)) = vcd_file {
        f.commit()?;
    }
    Ok(summary)
}

/// Bytes of `stim.hex` gathered before a write: large writes, few system calls.
const WRITE_CHUNK: usize = 1 << 20;

/// The lines of `stim.hex` and `expect.hex`, formatted into reused buffers as the cycles
/// come, and the traffic counts of the records. Full buffers go to a [`Writer`] thread.
struct Lines<'a> {
    d: &'a Design,
    stim_l: Layout,
    exp_l: Layout,
    /// The two layouts compiled for the line formatter (`None`: the bit-by-bit path).
    stim_p: Option<Packer>,
    exp_p: Option<Packer>,
    writer: Writer,
    stim_buf: Vec<u8>,
    exp_buf: Vec<u8>,
    /// Records in the buffers (one line each).
    buffered: u64,
    stalls: u64,
    bubbles: u64,
    resets: u64,
    waits: u64,
}

impl<'a> Lines<'a> {
    fn new(d: &'a Design, stage: &StagedDir) -> Result<Lines<'a>> {
        let (stim, expect) = (stage.create(STIM_HEX)?, stage.create(EXPECT_HEX)?);
        let (stim_l, exp_l) = (stim_layout(d), expect_layout(d));
        Ok(Lines {
            d,
            stim_p: Packer::new(&stim_l),
            exp_p: Packer::new(&exp_l),
            stim_l,
            exp_l,
            writer: Writer::new(stim, expect),
            stim_buf: Vec::with_capacity(WRITE_CHUNK + 256),
            exp_buf: Vec::with_capacity(WRITE_CHUNK / 4),
            buffered: 0,
            stalls: 0,
            bubbles: 0,
            resets: 0,
            waits: 0,
        })
    }

    fn record(&mut self, rec: &CycleRecord) -> Result<()> {
        self.stalls += !rec.ce as u64;
        self.bubbles += !rec.in_valid as u64;
        self.resets += rec.reset as u64;
        self.waits += (!rec.reset && rec.ce && rec.in_valid && !rec.in_ready) as u64;
        let (v, k) = stim_values_into(self.d, rec);
        match &self.stim_p {
            Some(p) => p.push_hex(&v[..k], &mut self.stim_buf),
            None => self.stim_l.push_hex(&v[..k], &mut self.stim_buf),
        }
        match &self.exp_p {
            Some(p) => p.push_hex(&expect_array(rec), &mut self.exp_buf),
            None => self.exp_l.push_hex(&expect_array(rec), &mut self.exp_buf),
        }
        self.buffered += 1;
        if self.stim_buf.len() >= WRITE_CHUNK {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        let (s, e) = self.writer.spare();
        let chunk = Chunk {
            stim: std::mem::replace(&mut self.stim_buf, s),
            expect: std::mem::replace(&mut self.exp_buf, e),
            lines: self.buffered,
        };
        self.buffered = 0;
        self.writer.send(chunk)
    }

    /// Writes what is left, closes both files, and puts the traffic counts in `counts`.
    fn finish(mut self, counts: &mut Counts) -> Result<(FileInfo, FileInfo)> {
        self.flush()?;
        counts.reset_cycles = self.resets;
        counts.stall_cycles = self.stalls;
        counts.bubble_cycles = self.bubbles;
        counts.input_waits = self.waits;
        let (stim, expect) = self.writer.finish()?;
        Ok((
            stim.finish(Some(self.stim_l.clone()))?,
            expect.finish(Some(self.exp_l.clone()))?,
        ))
    }
}

/// Full line buffers of both files, with their line count (one line per record in each).
struct Chunk {
    stim: Vec<u8>,
    expect: Vec<u8>,
    lines: u64,
}

/// Chunks queued for the writer (each about [`WRITE_CHUNK`] bytes of `stim.hex`).
const CHUNKS_QUEUED: usize = 2;

/// The thread that hashes and writes `stim.hex` and `expect.hex` (SHA-256 and the writes
/// were a fifth of the export's main thread), while the main thread formats the next lines.
/// The emptied buffers come back for reuse. Dropping it without [`Writer::finish`] (an
/// export that failed) stops the thread and waits for it.
struct Writer {
    tx: Option<SyncSender<Chunk>>,
    back: Receiver<Chunk>,
    handle: Option<JoinHandle<Result<(StagedFile, StagedFile)>>>,
}

impl Writer {
    fn new(mut stim: StagedFile, mut expect: StagedFile) -> Writer {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Chunk>(CHUNKS_QUEUED);
        let (back_tx, back) = std::sync::mpsc::channel();
        let handle = std::thread::spawn(move || {
            for mut c in rx {
                // One line per record in each buffer: no need to count the newlines again.
                stim.write_lines(&c.stim, c.lines)?;
                expect.write_lines(&c.expect, c.lines)?;
                c.stim.clear();
                c.expect.clear();
                // The main thread may have finished meanwhile: then the buffer is dropped.
                let _ = back_tx.send(c);
            }
            Ok((stim, expect))
        });
        Writer {
            tx: Some(tx),
            back,
            handle: Some(handle),
        }
    }

    /// Empty buffers: ones the writer is done with, or new ones.
    fn spare(&self) -> (Vec<u8>, Vec<u8>) {
        match self.back.try_recv() {
            Ok(c) => (c.stim, c.expect),
            Err(_) => (
                Vec::with_capacity(WRITE_CHUNK + 256),
                Vec::with_capacity(WRITE_CHUNK / 4),
            ),
        }
    }

    fn send(&mut self, c: Chunk) -> Result<()> {
        let sent = self.tx.as_ref().is_some_and(|tx| tx.send(c).is_ok());
        if sent {
            return Ok(());
        }
        // The writer stopped: its error says why.
        self.finish().map(|_| ())
    }

    /// Waits for every chunk to be written; the two files, to finish.
    fn finish(&mut self) -> Result<(StagedFile, StagedFile)> {
        drop(self.tx.take());
        let h = self.handle.take().expect("the writer is finished once");
        h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))
    }
}

impl Drop for Writer {
    fn drop(&mut self) {
        drop(self.tx.take());
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The ports and the waveform from the reference models (`cycle::Driver` on
/// `Design::eval`), as the export always ran before the fast path.
fn drive_reference(
    d: &Design,
    mut iter: Box<dyn Iterator<Item = Sample> + Send + '_>,
    traffic: Traffic,
    lines: &mut Lines,
    wave: &mut Waveform<impl std::io::Write>,
    vcd: &Path,
) -> Result<Driven> {
    let mut counts = Counts::default();
    let mut port_err: Option<ExportError> = None;
    let feed = std::iter::from_fn(|| {
        let s = iter.next()?;
        let input: Input = d.quantize_input(&s);
        let tok = d.eval(&input);
        let o = FastOut {
            out: tok.out,
            events: tok.events,
            flags: tok.flags,
        };
        note_sample(d, &input, &o, &mut counts, &mut port_err);
        Some((input, tok.out))
    });
    let mut driver = Driver::new(d, feed, traffic);
    loop {
        let regs = cycle::register_values(d, &driver.pipe);
        let Some(rec) = driver.next() else { break };
        lines.record(&rec)?;
        wave.sample(&cycle::values(d, &regs, &rec))
            .map_err(io(vcd))?;
    }
    let (check, cycles, conflicts) = (
        driver.check().clone(),
        driver.pipe.cycle,
        driver.pipe.conflicts,
    );
    // The feed borrows the counts: the driver goes first.
    drop(driver);
    Ok(Driven::new((counts, port_err), &check, cycles, conflicts))
}
