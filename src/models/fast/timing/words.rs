//! [`super::TimingPipe::drive`]'s clocks for a fully pipelined unit (initiation interval
//! 1), a block of up to 64 clocks at a time as word arithmetic on the block's masks rather
//! than one clock after the other. Apart from `timing.rs` because it is the same machine
//! written another way, and the per-clock loop there stays its reference (tests/fast.rs
//! holds the two, `FastPipe::drive` and the reference pipeline equal).
//!
//! ```text
//!   the block's draws --> C (ce), O (the source's offer), one bit per clock
//!   pending before each clock   Q = the carries of (~C) + (O & ~C) + pending    (a carry chain)
//!   takes                       T = C & (Q | O)                                 (in_ready is high)
//!   the valid bits at the end   the last `depth` takes of the C clocks, in C order
//!   outputs seen, tokens moved  counted by what entered and what is left (no token is lost)
//!   their checks                code = expected over the seen tokens, oldest first
//! ```
//!
//! Why each line is the per-clock machine:
//!
//! * The source (`traffic::drive`'s, the packed order): pending after a clock is `!ce & (offer | pending)`
//!   (a take needs `ce` and `in_ready`, always high here; an offer is ignored while one is
//!   pending). That is a carry chain: the carry out of a bit of `A + B` is
//!   `g | (p & carry_in)` with `g = A & B`, `p = A ^ B`; with `A = !C`, `B = O & !C`:
//!   `g = O & !C`, `p = !C & !O`, so `carry_out = !C & (O | carry_in)`. The carry into bit
//!   `i` is the pending bit before clock `i`, and the carries are `(A + B + pending) ^ A ^ B`.
//! * The valid bits: an enabled edge shifts them by one and loads the take into register
//!   0, a disabled one holds them; so after the block they are the takes of its last `depth`
//!   enabled clocks, newest in bit 0 (above them the old bits, if fewer clocks were enabled).
//!   An output is seen on an enabled clock with the last register valid, and its token then
//!   leaves: the outputs seen are the valid tokens before plus the takes minus the valid
//!   tokens after. The tokens that entered the last register, likewise for the first
//!   `depth - 1` registers.
//! * The tokens, oldest first, are the samples in the order taken (the source offers them
//!   in order and holds each until it is taken), so token `s` of the drive is sample
//!   `s mod n`; the tokens in the first `depth - 1` registers are those after the ones that
//!   entered the last register, and the checker's FIFO is the tokens not yet seen. Starting
//!   from empty registers, the token at the head of the FIFO is the one in the last
//!   register whenever that register is valid (both move on the same enabled edges, a reset
//!   empties both): each output seen is the head token's code, compared with its expected
//!   code. `timing.rs` sends a pipe that holds tokens already down its per-clock loop.

use super::{DriveStats, RING, Traffic};

/// The state a drive leaves behind: the valid bits, the last register's code, the codes of
/// the tokens in registers `0..depth - 1` (oldest first) and the stats.
pub(super) struct End {
    pub valid: u64,
    pub last: u16,
    pub ring: [u16; RING],
    pub len: usize,
    pub stats: DriveStats,
}

/// `cycles` clocks from clock `start` of a pipe of `depth >= 2` registers with interval 1
/// whose registers are all invalid (its last register's code `last`), the source offering
/// the samples whose codes are `codes` and the checker expecting `expected` of them.
pub(super) fn drive(
    depth: u32,
    last: u16,
    codes: &[u16],
    expected: &[u16],
    t: &Traffic,
    start: u64,
    cycles: u64,
) -> End {
    use rand::Rng;
    debug_assert!((2..64).contains(&depth) && codes.len() == expected.len());
    let (mut rng, packed, resets) = (t.stream(), t.packed(), t.resets());
    let n = codes.len() as u64;
    let keep = (1u64 << depth) - 1;
    // Registers 0..depth - 1 (all but the last).
    let front = keep >> 1;
    let (mut valid, mut last, mut pending) = (0u64, last, false);
    // Tokens, counted from the drive's first take: `tail` taken, `rh` entered the last
    // register, `fh` seen (or flushed).
    let (mut tail, mut rh, mut fh) = (0u64, 0u64, 0u64);
    let mut st = DriveStats {
        cycles,
        ..DriveStats::default()
    };
    let (mut c, end) = (start, start + cycles);
    while c < end {
        if resets.at(c) {
            // The outputs are seen, the valid bits clear, nothing moves.
            let (offer, ce) = packed.draw(rng.next_u64());
            pending |= offer;
            if (valid >> (depth - 1)) & 1 == 1 && ce {
                st.compared += 1;
                st.mismatches += (expected[(fh % n) as usize] != last) as u64;
                fh += 1;
            }
            st.flushed += tail - fh;
            (rh, fh, valid) = (tail, tail, 0);
            c += 1;
            continue;
        }
        let len = (end - c).min(64).min(resets.next(c) - c) as u32;
        let (offer_bits, ce_bits) = packed.draw_block(&mut rng, len);
        // The source: pending before each clock, from the carry chain (see the module).
        let a = !ce_bits & (u64::MAX >> (64 - len));
        let b = offer_bits & a;
        let sum = a as u128 + b as u128 + pending as u128;
        let carries = sum ^ (a ^ b) as u128;
        pending = (carries >> len) & 1 == 1;
        let takes = ce_bits & (carries as u64 | offer_bits);
        // The valid bits after the block: the takes of the last `depth` enabled clocks.
        let enabled = ce_bits.count_ones();
        let (mut rest, mut newest) = (ce_bits, 0u64);
        for j in 0..enabled.min(depth) {
            let bit = 63 - rest.leading_zeros();
            newest |= ((takes >> bit) & 1) << j;
            rest &= !(1u64 << bit);
        }
        let after = if enabled >= depth {
            newest
        } else {
            ((valid << enabled) | newest) & keep
        };
        let taken = takes.count_ones() as u64;
        let ones = |v: u64| v.count_ones() as u64;
        let seen = ones(valid) + taken - ones(after);
        let moved = ones(valid & front) + taken - ones(after & front);
        // Each output seen: the head token's code, checked against its expected code.
        st.mismatches += mismatches(codes, expected, fh % n, seen);
        st.compared += seen;
        st.accepted += taken;
        (tail, rh, fh) = (tail + taken, rh + moved, fh + seen);
        if moved > 0 {
            last = codes[((rh - 1) % n) as usize];
        }
        valid = after;
        c += len as u64;
    }
    st.in_flight = tail - fh;
    let mut ring = [0u16; RING];
    let len = (tail - rh) as usize;
    debug_assert_eq!(len as u32, (valid & front).count_ones());
    for (k, r) in ring.iter_mut().take(len).enumerate() {
        *r = codes[((rh + k as u64) % n) as usize];
    }
    End {
        valid,
        last,
        ring,
        len,
        stats: st,
    }
}

/// How many of the `count` samples from `from` on (round and round) have a code other
/// than the expected one.
fn mismatches(codes: &[u16], expected: &[u16], from: u64, count: u64) -> u64 {
    let (mut at, mut left, mut bad) = (from as usize, count as usize, 0u64);
    while left > 0 {
        let run = left.min(codes.len() - at);
        let (c, e) = (&codes[at..at + run], &expected[at..at + run]);
        bad += c.iter().zip(e).filter(|(c, e)| c != e).count() as u64;
        (at, left) = (0, left - run);
    }
    bad
}
