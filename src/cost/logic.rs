//! A stage's logic as the pipelining sees it: segments between the places a register may
//! go ([`Seg`]), chained into paths side by side ([`StageLogic`]), with the cut-mask bit the
//! RTL gives each place.
//!
//! ```text
//!   path:  [seg 0]--(bit b0)--[seg 1]--(bit b1)-- ... --[seg m]      b_i = rtl_bit or i
//!   fine:  the same logic in more segments (cuts the RTL gained later)
//! ```

use super::{Block, Part, cuts};
use serde::Serialize;

/// A stretch of a block's logic between two places a pipeline register may go
/// (`../shared/SPEC.md` section 11, `cuts`), and the bits a register put after it holds:
/// the live signals of its path at that point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Seg {
    pub block: Block,
    pub bits: u32,
    /// The bit of the RTL's cut mask that puts a register after this segment, when it is
    /// not the segment's position in its path: a cut added to a block after its first ones
    /// takes the next free bit, so that the older bits keep their places (and every
    /// configuration built with them its `CUT_*` value). `None`: the position.
    #[serde(skip)]
    pub rtl_bit: Option<u32>,
}

impl Seg {
    pub const fn new(block: Block, bits: u32) -> Seg {
        Seg {
            block,
            bits,
            rtl_bit: None,
        }
    }

    /// [`Seg::new`] whose cut is the RTL's mask bit `bit` (see [`Seg::rtl_bit`]).
    pub const fn with_rtl_bit(block: Block, bits: u32, bit: u32) -> Seg {
        Seg {
            block,
            bits,
            rtl_bit: Some(bit),
        }
    }

    /// The cut-mask bit of a register after segment `i` of `path`.
    pub fn mask_bit(path: &[Seg], i: usize) -> u32 {
        path[i].rtl_bit.unwrap_or(i as u32)
    }
}

/// A stage's logic: its paths side by side (the angle unit's square root beside its
/// correction polynomial; one path elsewhere), each a chain of [`Seg`]s. With no cut it is
/// the one [`Block`] of [`StageLogic::block`].
///
/// `fine`, when a block has it: the same logic in more segments, with the cuts the RTL
/// gained later (their [`Seg::rtl_bit`]s). `cuts::choose` takes it only for a clock that
/// `paths` cannot meet, so that every configuration that met its clock before keeps its
/// cuts (and its exported bytes); on the part of `fine_first_on`, from the start.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageLogic {
    pub paths: Vec<Vec<Seg>>,
    pub fine: Option<Vec<Vec<Seg>>>,
    /// The part the fine segments' delays were fitted on where the coarse ones are known
    /// to be short there (exp_y's shift on the UP5K): on it `cuts::choose` takes the fine
    /// segments first and the uncut stage's path is theirs ([`StageLogic::block_on`]).
    pub fine_first_on: Option<Part>,
}

impl StageLogic {
    /// One path of `segs`.
    pub fn path(segs: Vec<Seg>) -> StageLogic {
        StageLogic {
            paths: vec![segs],
            fine: None,
            fine_first_on: None,
        }
    }

    /// `self` with the finer segmentation `segs` of its one path (see [`StageLogic::fine`]).
    pub fn with_fine(mut self, segs: Vec<Seg>) -> StageLogic {
        self.fine = Some(vec![segs]);
        self
    }

    /// [`StageLogic::with_fine`], the fine segments taken first on `part` (see
    /// [`StageLogic::fine_first_on`]). They must be the coarse ones' logic: the same area.
    pub fn with_fine_first_on(self, segs: Vec<Seg>, part: Part) -> StageLogic {
        let mut s = self.with_fine(segs);
        s.fine_first_on = Some(part);
        s
    }

    /// Whether the fine segments are the stage's model on `part` from the start.
    pub fn fine_first(&self, part: Part) -> bool {
        self.fine.is_some() && self.fine_first_on == Some(part)
    }

    /// The paths a cut was chosen on: the fine ones for a [`cuts::Cut`] that uses them.
    pub fn paths_of(&self, cut: &cuts::Cut) -> &[Vec<Seg>] {
        match &self.fine {
            Some(f) if cut.fine => f,
            _ => &self.paths,
        }
    }

    /// A block that cannot be cut.
    pub fn whole(b: Block) -> StageLogic {
        StageLogic::path(vec![Seg::new(b, 0)])
    }

    /// `b` after the last segment of the first path (it joins that segment).
    pub fn then(mut self, b: Block) -> StageLogic {
        let last = self.paths[0].last_mut().expect("a path has a segment");
        last.block = last.block.then(b);
        if let Some(f) = &mut self.fine {
            let last = f[0].last_mut().expect("a path has a segment");
            last.block = last.block.then(b);
        }
        self
    }

    /// The stage uncut: each path's segments chained, the paths side by side.
    pub fn block(&self) -> Block {
        beside(&self.paths)
    }

    /// The stage uncut on `part`: [`StageLogic::block`], or the fine segments' chain where
    /// they are taken first on it (the same area, their delay).
    pub fn block_on(&self, part: Part) -> Block {
        match &self.fine {
            Some(f) if self.fine_first(part) => beside(f),
            _ => self.block(),
        }
    }
}

/// Paths side by side, each its segments chained.
fn beside(paths: &[Vec<Seg>]) -> Block {
    paths
        .iter()
        .map(|p| chain(p))
        .fold(Block::NONE, Block::beside)
}

/// Segments one after the other.
pub fn chain(segs: &[Seg]) -> Block {
    segs.iter().fold(Block::NONE, |a, s| a.then(s.block))
}
