//! The spring force loop's data layout: springs gathered into *runs* of consecutive index pairs.
//!
//! A grid or tube cloth numbers its points row by row, so its springs come in long families that
//! differ only by a shift: structural springs along a row join `(i, i + 1)`, down a column
//! `(i, i + columns)`, shear and bending ones `(i, i + columns ± 1)`, `(i, i + 2)`, ... A *run* is
//! such a family: springs `a = first + j`, `b = first + offset + j` for `j` in `0..len`. In a run
//! the positions, velocities and force accumulators of both ends are contiguous in memory, so the
//! force loop reads and writes them a block of [`BLOCK`] springs at a time with vector loads and
//! stores instead of scattered ones, and the square roots and divisions of a block go through the
//! vector unit together. Per-spring constants are stored as separate arrays (structure of arrays)
//! in run order.
//!
//! Springs that are in no run of at least [`BLOCK`] springs (seams, hand-added springs, irregular
//! meshes) are kept as plain [`Spring`]s and take the scalar loop.
//!
//! The force on each spring is the same expression as in [`crate::forces`], evaluated in the same
//! floating-point operations; only the order in which the forces are summed into each point
//! changes with the layout (it is fixed by the cloth, so results stay deterministic).

use crate::cloth::Spring;
use crate::spring_runs_wide::Width;
use glam::DVec3;

/// Springs per vector block: eight measured fastest on the benchmark machine (4: 138, 8: 155, 16:
/// 125 M springs/s; AVX2 code was slower than SSE2 on its Zen 1 core).
pub(crate) const BLOCK: usize = 8;

/// Springs `a = first + j`, `b = first + offset + j`, `j` in `0..len`, whose constants are at
/// `start..start + len` of the run arrays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Run {
    pub(crate) first: u32,
    pub(crate) offset: u32,
    pub(crate) start: u32,
    pub(crate) len: u32,
}

/// Runs of springs with their constants in structure-of-arrays form (run order), and the sweep
/// over them that every spring pass shares: the force loop here, XPBD's one-iteration
/// projection in `integrators::xpbd`. A pass says what it does to a block of [`BLOCK`] springs
/// and to one spring ([`SpringPass`]); [`RunLayout::sweep`] walks the runs.
#[derive(Clone, Debug, Default)]
pub(crate) struct RunLayout {
    runs: Vec<Run>,
    /// Rest length per run spring, m.
    rest: Vec<f64>,
    /// Stiffness per run spring, N/m.
    stiffness: Vec<f64>,
    /// Dashpot per run spring, N s/m (empty for an undamped layout).
    damping: Vec<f64>,
    /// Whether the dashpots are kept.
    damped: bool,
}

/// What a spring pass does to the springs of a [`RunLayout`].
pub(crate) trait SpringPass {
    /// The [`BLOCK`] springs `(a + j, b + j)` with their constants (rest lengths, stiffnesses,
    /// dashpots; zero dashpots in an undamped layout).
    fn block(&mut self, a: usize, b: usize, consts: [&[f64; BLOCK]; 3]);
    /// One spring.
    fn one(&mut self, spring: &Spring);
    /// The `n < BLOCK` springs `(a + j, b + j)` at the end of a run, their constants from `c`
    /// on in `layout`: one at a time through [`SpringPass::one`] unless the pass does better.
    #[inline(always)]
    fn tail(&mut self, layout: &RunLayout, a: usize, b: usize, c: usize, n: usize) {
        layout.one_by_one(self, a, b, c, n);
    }
    /// One run ([`Run`]): its full blocks through [`SpringPass::block`], then its tail
    /// ([`RunLayout::run_blocks`]) unless the pass does better with the same updates in the
    /// same order.
    #[inline(always)]
    fn run(&mut self, layout: &RunLayout, run: Run) {
        layout.run_blocks(self, run);
    }
}

/// The constants of a run's tail: rest lengths, stiffnesses and (`None` undamped) dashpots.
pub(crate) type TailConsts<'a> = (&'a [f64], &'a [f64], Option<&'a [f64]>);

/// The dashpots of a block of an undamped layout.
const NO_DAMPING: [f64; BLOCK] = [0.0; BLOCK];

impl RunLayout {
    /// An empty layout; `damped` keeps the dashpots.
    pub(crate) fn new(damped: bool) -> Self {
        Self {
            damped,
            ..Self::default()
        }
    }

    /// Appends `group` (consecutive pairs of one offset, at least [`BLOCK`] springs) as a run.
    pub(crate) fn push_run(&mut self, group: &[Spring]) {
        self.runs.push(Run {
            first: group[0].a,
            offset: group[0].b - group[0].a,
            start: self.rest.len() as u32,
            len: group.len() as u32,
        });
        self.push_constants(group.iter());
    }

    /// Appends the constants of `springs` after the runs' (for blocks laid out by the caller);
    /// returns where they start.
    pub(crate) fn push_constants<'a>(&mut self, springs: impl Iterator<Item = &'a Spring>) -> u32 {
        let start = self.rest.len() as u32;
        for s in springs {
            self.rest.push(s.rest_length);
            self.stiffness.push(s.stiffness);
            if self.damped {
                self.damping.push(s.damping);
            }
        }
        start
    }

    /// Springs whose constants are stored (in runs, or in the caller's blocks).
    pub(crate) fn len(&self) -> usize {
        self.rest.len()
    }

    /// The runs, in sweep order.
    #[cfg(test)]
    pub(crate) fn runs(&self) -> &[Run] {
        &self.runs
    }

    /// The [`BLOCK`] constants from `c` on: rest lengths, stiffnesses, dashpots.
    #[inline(always)]
    pub(crate) fn consts(&self, c: usize) -> [&[f64; BLOCK]; 3] {
        let damping = if self.damped {
            block(&self.damping, c)
        } else {
            &NO_DAMPING
        };
        [block(&self.rest, c), block(&self.stiffness, c), damping]
    }

    /// The spring `(a, b)` whose constants are at `c`.
    #[inline(always)]
    pub(crate) fn spring(&self, a: usize, b: usize, c: usize) -> Spring {
        Spring {
            a: a as u32,
            b: b as u32,
            rest_length: self.rest[c],
            stiffness: self.stiffness[c],
            damping: if self.damped { self.damping[c] } else { 0.0 },
        }
    }

    /// Every run in order: its full blocks of [`BLOCK`] springs through [`SpringPass::block`],
    /// then its tail one spring at a time through [`SpringPass::one`].
    #[inline(always)]
    pub(crate) fn sweep(&self, pass: &mut impl SpringPass) {
        for run in &self.runs {
            pass.run(self, *run);
        }
    }

    /// One run: its full blocks of [`BLOCK`] springs through [`SpringPass::block`], then its
    /// tail through [`SpringPass::tail`].
    #[inline(always)]
    pub(crate) fn run_blocks(&self, pass: &mut (impl SpringPass + ?Sized), run: Run) {
        let (first, offset, start, len) = run.unpack();
        let full = len / BLOCK * BLOCK;
        for j in (0..full).step_by(BLOCK) {
            let a = first + j;
            pass.block(a, a + offset, self.consts(start + j));
        }
        if full < len {
            let a = first + full;
            pass.tail(self, a, a + offset, start + full, len - full);
        }
    }

    /// The `n` springs `(a + j, b + j)`, constants from `c` on, one at a time through
    /// [`SpringPass::one`] (the order of a tail whose ends overlap).
    #[inline(always)]
    pub(crate) fn one_by_one(
        &self,
        pass: &mut (impl SpringPass + ?Sized),
        a: usize,
        b: usize,
        c: usize,
        n: usize,
    ) {
        for j in 0..n {
            pass.one(&self.spring(a + j, b + j, c + j));
        }
    }

    /// The constants of a tail of `n` springs from `c` on ([`RunLayout::consts_n`]) when its
    /// `a` ends `a..a + n` and `b` ends `b..b + n` are apart: then each point takes one update
    /// from it, so all its `a` updates before its `b` ones are the one-by-one order's result
    /// and a vector block may take it. `None` when they overlap.
    #[inline(always)]
    pub(crate) fn apart_tail(
        &self,
        a: usize,
        b: usize,
        c: usize,
        n: usize,
    ) -> Option<TailConsts<'_>> {
        (b - a >= n).then(|| self.consts_n(c, n))
    }

    /// [`RunLayout::sweep`] for the points `lo..hi` alone: the same blocks and tails in the
    /// same order, skipping those whose springs have neither end in `lo..hi` (the pass itself
    /// drops the updates of ends outside; the skipping only saves the work).
    #[inline(always)]
    pub(crate) fn sweep_touching(&self, lo: usize, hi: usize, pass: &mut impl SpringPass) {
        for run in &self.runs {
            let (first, offset, start, len) = run.unpack();
            if first >= hi || first + offset + len <= lo {
                continue;
            }
            let full = len / BLOCK * BLOCK;
            // block starts `j` whose `a` ends (`first + j ..`) or `b` ends (`.. + offset`)
            // may reach `lo..hi`, in increasing order
            let (lo, hi, first, offset) =
                (lo as isize, hi as isize, first as isize, offset as isize);
            let block = BLOCK as isize;
            let b_ends = (lo - first - offset - block + 1, hi - first - offset);
            let a_ends = (lo - first - block + 1, hi - first);
            let spans = if b_ends.1 >= a_ends.0 {
                [(b_ends.0, a_ends.1), (0, 0)]
            } else {
                [b_ends, a_ends]
            };
            let mut next = 0usize;
            for (s, e) in spans {
                let e = e.clamp(0, len as isize) as usize;
                let s = s.clamp(0, len as isize) as usize;
                let mut j = (s / BLOCK * BLOCK).max(next);
                while j < e {
                    let a = first as usize + j;
                    if j < full {
                        pass.block(a, a + offset as usize, self.consts(start + j));
                        j += BLOCK;
                    } else {
                        pass.tail(self, a, a + offset as usize, start + full, len - full);
                        j = len;
                    }
                }
                next = next.max(j);
            }
        }
    }

    /// [`RunLayout::sweep`] cut to the blocks that may reach the points `lo..hi`: of each run,
    /// its blocks from the one holding the first spring whose `b` end reaches `lo` up to the
    /// last whose `a` ends start below `hi` (with the tail if it gets there), as one shorter
    /// run through [`SpringPass::run`]. Its blocks and tail are the run's own, and the blocks
    /// left out touch no point of `lo..hi`, so those points get exactly the sweep's updates in
    /// its order (for a pass whose runs give the one-by-one bits); the pass writes the other
    /// ends too (into a buffer of the caller's own: their sums are partial).
    #[inline(always)]
    pub(crate) fn sweep_around(&self, lo: usize, hi: usize, pass: &mut impl SpringPass) {
        for run in &self.runs {
            let (first, offset, start, len) = run.unpack();
            let full = len / BLOCK * BLOCK;
            // springs before `from` have both ends below `lo`, those from `to` on both at or
            // above `hi`
            let from = lo.saturating_sub(first + offset) / BLOCK * BLOCK;
            let to = hi.saturating_sub(first).next_multiple_of(BLOCK);
            let to = if to > full { len } else { to };
            if from >= to {
                continue;
            }
            let cut = |i: usize| i as u32;
            pass.run(
                self,
                Run {
                    first: cut(first + from),
                    offset: run.offset,
                    start: cut(start + from),
                    len: cut(to - from),
                },
            );
        }
    }

    /// The `n` constants from `c` on: rest lengths, stiffnesses and (`None` undamped) dashpots.
    #[inline(always)]
    pub(crate) fn consts_n(&self, c: usize, n: usize) -> TailConsts<'_> {
        (
            &self.rest[c..c + n],
            &self.stiffness[c..c + n],
            self.damped.then(|| &self.damping[c..c + n]),
        )
    }
}

/// One class of springs (all undamped, or all with a dashpot) laid out in runs.
#[derive(Clone, Debug, Default)]
pub(crate) struct SpringRuns {
    /// The runs of at least [`BLOCK`] springs.
    layout: RunLayout,
    /// Springs in no run of at least [`BLOCK`] springs.
    loose: Vec<Spring>,
    /// The vector unit the force loop runs on (the widest the processor has).
    width: Width,
}

/// The spring force pass over a layout: adds the forces at `pos` (and, `DAMPED`, the dashpots'
/// at `vel`) into `out`.
struct AddForces<'a, const DAMPED: bool> {
    pos: &'a [DVec3],
    vel: &'a [DVec3],
    out: &'a mut [DVec3],
}

impl<const DAMPED: bool> SpringPass for AddForces<'_, DAMPED> {
    #[inline(always)]
    fn block(&mut self, a: usize, b: usize, consts: [&[f64; BLOCK]; 3]) {
        spring_block::<DAMPED>(self.pos, self.vel, self.out, a, b, consts);
    }

    #[inline(always)]
    fn one(&mut self, spring: &Spring) {
        spring_one::<DAMPED>(spring, self.pos, self.vel, self.out);
    }
}

/// [`AddForces`] for the points `lo..lo + out.len()` alone (`out[k]` is point `lo + k`): each
/// update of a point in range exactly as [`AddForces`] makes it, in its order; the updates of
/// points outside are dropped.
struct AddForcesIn<'a, const DAMPED: bool> {
    pos: &'a [DVec3],
    vel: &'a [DVec3],
    lo: usize,
    out: &'a mut [DVec3],
}

impl<const DAMPED: bool> SpringPass for AddForcesIn<'_, DAMPED> {
    #[inline(always)]
    fn block(&mut self, a: usize, b: usize, consts: [&[f64; BLOCK]; 3]) {
        let f = block_forces::<DAMPED>(self.pos, self.vel, a, b, consts);
        let (lo, hi) = (self.lo, self.lo + self.out.len());
        if a >= lo && b >= lo && a.max(b) + BLOCK <= hi {
            spring_block_at(self.out, a - lo, b - lo, &f);
            return;
        }
        for (j, f) in f.iter().enumerate() {
            if (lo..hi).contains(&(a + j)) {
                self.out[a + j - lo] += *f;
            }
        }
        for (j, f) in f.iter().enumerate() {
            if (lo..hi).contains(&(b + j)) {
                self.out[b + j - lo] -= *f;
            }
        }
    }

    #[inline(always)]
    fn one(&mut self, spring: &Spring) {
        spring_one_in::<DAMPED>(spring, self.pos, self.vel, self.lo, self.out);
    }
}

/// [`spring_one`] for the points `lo..lo + out.len()` alone (`out[k]` is point `lo + k`).
#[inline(always)]
pub(crate) fn spring_one_in<const DAMPED: bool>(
    s: &Spring,
    pos: &[DVec3],
    vel: &[DVec3],
    lo: usize,
    out: &mut [DVec3],
) {
    let range = lo..lo + out.len();
    let (a, b) = (s.a as usize, s.b as usize);
    let (in_a, in_b) = (range.contains(&a), range.contains(&b));
    if !(in_a || in_b) {
        return;
    }
    let f = one_force::<DAMPED>(s, pos, vel);
    if in_a {
        out[a - lo] += f;
    }
    if in_b {
        out[b - lo] -= f;
    }
}

impl SpringRuns {
    /// Lays out `springs` (each with `a < b`, sorted by `(b - a, a)`, as [`sorted`] gives) in
    /// runs; `damped` keeps the dashpots.
    pub(crate) fn new(springs: &[Spring], damped: bool) -> Self {
        let mut out = SpringRuns {
            layout: RunLayout::new(damped),
            loose: Vec::new(),
            width: Width::detect(),
        };
        for (i, len) in maximal_runs(springs) {
            let group = &springs[i..i + len];
            if len >= BLOCK {
                out.layout.push_run(group);
            } else {
                out.loose.extend_from_slice(group);
            }
        }
        out
    }

    /// Springs in runs.
    pub(crate) fn in_runs(&self) -> usize {
        self.layout.len()
    }

    /// Springs outside runs.
    pub(crate) fn loose(&self) -> usize {
        self.loose.len()
    }

    /// Adds the forces of undamped springs into `out`: `k (1 - L/|d|) d` on `a`, its opposite on
    /// `b`, with `d = x_b - x_a` (a spring of zero length exerts none). `vel` is not read.
    pub(crate) fn add_undamped(&self, pos: &[DVec3], out: &mut [DVec3]) {
        self.add::<false>(pos, &[], out);
    }

    /// Adds the forces of springs with a dashpot into `out`:
    /// `(k (1 - L/|d|) + c (Δv·d)/|d|²) d` on `a`, its opposite on `b`.
    pub(crate) fn add_damped(&self, pos: &[DVec3], vel: &[DVec3], out: &mut [DVec3]) {
        self.add::<true>(pos, vel, out);
    }

    /// The force loop on the widest vector unit of the processor (`spring_runs_wide`).
    #[inline(always)]
    fn add<const DAMPED: bool>(&self, pos: &[DVec3], vel: &[DVec3], out: &mut [DVec3]) {
        crate::spring_runs_wide::add::<DAMPED>(self.width, self, pos, vel, out);
    }

    /// The force loop: blocks of [`BLOCK`] springs along each run, the run's tail and the loose
    /// springs one at a time, of the springs that may reach the points `lo..hi`
    /// ([`SpringRuns::sweep_around`]; `0..n`: every spring in the whole loop's order). `DAMPED`
    /// picks the formula at compile time (the undamped loop reads no velocities and no
    /// dashpots). Compiled for the baseline vector unit here and for wider ones in
    /// `spring_runs_wide`.
    #[inline(always)]
    pub(crate) fn add_scalar<const DAMPED: bool>(
        &self,
        pos: &[DVec3],
        vel: &[DVec3],
        (lo, hi): (usize, usize),
        out: &mut [DVec3],
    ) {
        self.sweep_around(lo, hi, &mut AddForces::<DAMPED> { pos, vel, out });
    }

    /// [`SpringRuns::add_scalar`] for the points `lo..lo + out.len()` alone (`out[k]` is point
    /// `lo + k`): their forces bit for bit as the whole loop adds them, reading `pos` (and
    /// `vel`) of any point. Chunks of points can so be summed on different threads.
    #[inline(always)]
    pub(crate) fn add_scalar_in<const DAMPED: bool>(
        &self,
        pos: &[DVec3],
        vel: &[DVec3],
        lo: usize,
        out: &mut [DVec3],
    ) {
        let hi = lo + out.len();
        self.sweep_touching(lo, hi, &mut AddForcesIn::<DAMPED> { pos, vel, lo, out });
    }

    /// Adds the forces on the points `lo..lo + out.len()` into `out` (`out[k]` is point
    /// `lo + k`), bit for bit what [`SpringRuns::add_undamped`] (`DAMPED` false) or
    /// [`SpringRuns::add_damped`] adds to them, on the widest vector unit.
    #[inline(always)]
    pub(crate) fn add_in<const DAMPED: bool>(
        &self,
        pos: &[DVec3],
        vel: &[DVec3],
        lo: usize,
        out: &mut [DVec3],
    ) {
        crate::spring_runs_wide::add_in::<DAMPED>(self.width, self, pos, vel, lo, out);
    }

    /// Adds into `out` (as long as the cloth: a buffer of the caller's own) the forces of the
    /// springs that may reach the points `lo..hi` ([`SpringRuns::sweep_around`]), on the widest
    /// vector unit: the points `lo..hi` get bit for bit what [`SpringRuns::add_undamped`]
    /// (`DAMPED` false) or [`SpringRuns::add_damped`] adds to them; the other entries partial
    /// sums, not to be read. Unlike [`SpringRuns::add_in`] it runs the whole loop's own blocks
    /// unmasked (AVX2: its row runs carried in registers), so a chunk of points costs what its
    /// share of the loop costs.
    #[inline(always)]
    pub(crate) fn add_around<const DAMPED: bool>(
        &self,
        pos: &[DVec3],
        vel: &[DVec3],
        lo: usize,
        hi: usize,
        out: &mut [DVec3],
    ) {
        crate::spring_runs_wide::add_around::<DAMPED>(self.width, self, pos, vel, lo, hi, out);
    }

    /// The force loop's sweep for the points `lo..hi` alone ([`RunLayout::sweep_touching`]), the
    /// loose springs through [`SpringPass::one`] when an end is in range.
    #[inline(always)]
    pub(crate) fn sweep_touching(&self, lo: usize, hi: usize, pass: &mut impl SpringPass) {
        self.layout.sweep_touching(lo, hi, pass);
        self.loose_touching(lo, hi, pass);
    }

    /// The loose springs with an end in `lo..hi` through [`SpringPass::one`], in their order.
    #[inline(always)]
    fn loose_touching(&self, lo: usize, hi: usize, pass: &mut impl SpringPass) {
        for s in &self.loose {
            if (lo..hi).contains(&(s.a as usize)) || (lo..hi).contains(&(s.b as usize)) {
                pass.one(s);
            }
        }
    }

    /// The force loop's sweep for a pass that writes into a buffer of its own: the runs cut to
    /// what may reach the points `lo..hi` ([`RunLayout::sweep_around`]), then the loose springs
    /// with an end in range, one at a time: those points get the whole loop's updates in its
    /// order (`0..n`: every spring, the runs, then the loose springs).
    #[inline(always)]
    pub(crate) fn sweep_around(&self, lo: usize, hi: usize, pass: &mut impl SpringPass) {
        self.layout.sweep_around(lo, hi, pass);
        self.loose_touching(lo, hi, pass);
    }
}

impl Run {
    /// `(first, offset, start, len)` as indices.
    #[inline(always)]
    pub(crate) fn unpack(&self) -> (usize, usize, usize, usize) {
        (
            self.first as usize,
            self.offset as usize,
            self.start as usize,
            self.len as usize,
        )
    }
}

/// The maximal runs of `springs` (each with `a < b`, in [`sorted`] order) as `(index of the
/// first, length)`: consecutive springs `(a + j, a + offset + j)` of one offset. Every spring is
/// in exactly one run (a lone spring is a run of length 1).
pub(crate) fn maximal_runs(springs: &[Spring]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut i = 0;
    std::iter::from_fn(move || {
        let s = *springs.get(i)?;
        let offset = s.b - s.a;
        let mut len = 1;
        while let Some(t) = springs.get(i + len) {
            if t.a == s.a + len as u32 && t.b - t.a == offset {
                len += 1;
            } else {
                break;
            }
        }
        let run = (i, len);
        i += len;
        Some(run)
    })
}

/// `springs` with `a < b` (a spring's force is symmetric in its ends), sorted by `(b - a, a)` so
/// that the springs of one family become runs. The sort is stable: equal pairs keep their order.
pub(crate) fn sorted(springs: impl Iterator<Item = Spring>) -> Vec<Spring> {
    let mut v: Vec<Spring> = springs
        .map(|s| {
            if s.a < s.b {
                s
            } else {
                Spring {
                    a: s.b,
                    b: s.a,
                    ..s
                }
            }
        })
        .collect();
    v.sort_by_key(|s| (s.b - s.a, s.a));
    v
}

/// `BLOCK` constants from `v[c..]`.
#[inline(always)]
fn block(v: &[f64], c: usize) -> &[f64; BLOCK] {
    v[c..c + BLOCK].try_into().expect("a block of constants")
}

/// `(1/|d|, 1/|d|²)` from `l2 = |d|²`, as `(sqrt(l2) q, q)` with `q = 1/l2`: the square root
/// and the division side by side, not one waiting for the other (the vector blocks of
/// `spring_runs_wide` wait on them: session 12). Within 1.5 ulp of `1/|d|` (three correctly
/// rounded operations; tested), one rounding more than `1 / sqrt(l2)`.
#[inline(always)]
fn inverse_length(l2: f64) -> (f64, f64) {
    let q = 1.0 / l2;
    (l2.sqrt() * q, q)
}

/// The force coefficient `c` of a spring with `f_a = c d`, `f_b = -c d`, from `l2 = |d|²`,
/// `r = Δv·d` and its constants: `k (1 - L/|d|)` undamped, `k (1 - L/|d|) + c_d r/|d|²` with a
/// dashpot (its `1/|d|` and `1/|d|²` from [`inverse_length`]); 0 for a spring of zero length.
#[inline(always)]
fn coefficient<const DAMPED: bool>(l2: f64, r: f64, rest: f64, k: f64, damping: f64) -> f64 {
    let c = if DAMPED {
        let (inv, q) = inverse_length(l2);
        k * (1.0 - rest * inv) + damping * (r * q)
    } else {
        k * (1.0 - rest / l2.sqrt())
    };
    if l2 > 0.0 { c } else { 0.0 }
}

/// The force on the `a` end of one spring (the scalar path).
#[inline(always)]
fn one_force<const DAMPED: bool>(s: &Spring, pos: &[DVec3], vel: &[DVec3]) -> DVec3 {
    let (a, b) = (s.a as usize, s.b as usize);
    let d = pos[b] - pos[a];
    let r = if DAMPED {
        (vel[b] - vel[a]).dot(d)
    } else {
        0.0
    };
    d * coefficient::<DAMPED>(d.length_squared(), r, s.rest_length, s.stiffness, s.damping)
}

/// One spring (the scalar path).
#[inline(always)]
pub(crate) fn spring_one<const DAMPED: bool>(
    s: &Spring,
    pos: &[DVec3],
    vel: &[DVec3],
    out: &mut [DVec3],
) {
    let f = one_force::<DAMPED>(s, pos, vel);
    out[s.a as usize] += f;
    out[s.b as usize] -= f;
}

/// `BLOCK` springs `(a + j, b + j)`; `consts` = rest lengths, stiffnesses, dashpots (the
/// dashpots and `vel` are read only when `DAMPED`).
#[inline(always)]
fn spring_block<const DAMPED: bool>(
    pos: &[DVec3],
    vel: &[DVec3],
    out: &mut [DVec3],
    a: usize,
    b: usize,
    consts: [&[f64; BLOCK]; 3],
) {
    let f = block_forces::<DAMPED>(pos, vel, a, b, consts);
    spring_block_at(out, a, b, &f);
}

/// Adds the block's forces `f` at `out[a..]` and subtracts them at `out[b..]`, all `a` ends
/// first.
#[inline(always)]
fn spring_block_at(out: &mut [DVec3], a: usize, b: usize, f: &[DVec3; BLOCK]) {
    let oa: &mut [DVec3; BLOCK] = (&mut out[a..a + BLOCK]).try_into().expect("block");
    for j in 0..BLOCK {
        oa[j] += f[j];
    }
    let ob: &mut [DVec3; BLOCK] = (&mut out[b..b + BLOCK]).try_into().expect("block");
    for j in 0..BLOCK {
        ob[j] -= f[j];
    }
}

/// The forces on the `a` ends of the `BLOCK` springs `(a + j, b + j)`, as in [`spring_block`].
#[inline(always)]
fn block_forces<const DAMPED: bool>(
    pos: &[DVec3],
    vel: &[DVec3],
    a: usize,
    b: usize,
    consts: [&[f64; BLOCK]; 3],
) -> [DVec3; BLOCK] {
    let [rest, k, damping] = consts;
    let pa: &[DVec3; BLOCK] = pos[a..a + BLOCK].try_into().expect("block");
    let pb: &[DVec3; BLOCK] = pos[b..b + BLOCK].try_into().expect("block");
    let mut d = [DVec3::ZERO; BLOCK];
    let mut l2 = [0.0; BLOCK];
    let mut r = [0.0; BLOCK];
    if DAMPED {
        let va: &[DVec3; BLOCK] = vel[a..a + BLOCK].try_into().expect("block");
        let vb: &[DVec3; BLOCK] = vel[b..b + BLOCK].try_into().expect("block");
        for j in 0..BLOCK {
            d[j] = pb[j] - pa[j];
            l2[j] = d[j].length_squared();
            r[j] = (vb[j] - va[j]).dot(d[j]);
        }
    } else {
        for j in 0..BLOCK {
            d[j] = pb[j] - pa[j];
            l2[j] = d[j].length_squared();
        }
    }
    // the square roots and divisions of the block side by side, then the forces
    let mut coef = [0.0; BLOCK];
    for j in 0..BLOCK {
        coef[j] = coefficient::<DAMPED>(l2[j], r[j], rest[j], k[j], damping[j]);
    }
    let mut f = [DVec3::ZERO; BLOCK];
    for j in 0..BLOCK {
        f[j] = d[j] * coef[j];
    }
    f
}

/// A small deterministic pseudo-random sequence in [-1, 1), for jittering test cloths.
#[cfg(test)]
pub(crate) fn test_noise(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth::{Cloth, GridSprings, SpringKind, SpringParams};
    use crate::forces::{SpringSet, add_spring_forces};

    /// A 23 x 9 tube with jittered positions and velocities, bending springs without a dashpot,
    /// and three hand-added springs (two with the ends the "wrong" way round).
    fn jittered_tube() -> Cloth {
        let (columns, rows, spacing) = (23, 9, 0.02);
        let r = columns as f64 * spacing / std::f64::consts::TAU;
        let p = SpringParams {
            stiffness: 20.0,
            damping: 0.002,
        };
        let mut c = Cloth::tube(
            columns,
            rows,
            |j, i| {
                let a = i as f64 / columns as f64 * std::f64::consts::TAU;
                DVec3::new(r * a.sin(), -(j as f64) * spacing, r * a.cos())
            },
            0.001,
            GridSprings {
                structural: p,
                shear: p,
                bending: p,
            },
        );
        c.add_spring(40, 3, SpringKind::Structural, SpringParams::new(7.0));
        c.add_spring(100, 7, SpringKind::Structural, p);
        c.add_spring(11, 150, SpringKind::Bending, p);
        for (s, kind) in c.springs.iter_mut().zip(&c.spring_kinds) {
            if *kind == SpringKind::Bending {
                s.damping = 0.0;
            }
        }
        let mut seed = 7;
        for i in 0..c.len() {
            let dp = DVec3::new(
                test_noise(&mut seed),
                test_noise(&mut seed),
                test_noise(&mut seed),
            );
            let dv = DVec3::new(
                test_noise(&mut seed),
                test_noise(&mut seed),
                test_noise(&mut seed),
            );
            c.pos[i] += dp * 0.004;
            c.vel[i] = dv * 0.3;
        }
        c
    }

    /// The spring forces one spring at a time in the cloth's own order, from the textbook form
    /// `k (|P| - L) u + c (Δv·u) u`.
    fn reference_forces(c: &Cloth) -> Vec<DVec3> {
        let mut out = vec![DVec3::ZERO; c.len()];
        for s in &c.springs {
            let (a, b) = (s.a as usize, s.b as usize);
            let p = c.pos[b] - c.pos[a];
            let u = p / p.length();
            let f = u
                * (s.stiffness * (p.length() - s.rest_length)
                    + s.damping * (c.vel[b] - c.vel[a]).dot(u));
            out[a] += f;
            out[b] -= f;
        }
        out
    }

    /// The relative error of `y` as `1 / sqrt(l2)`, from the residual `y² l2 - 1` (twice the
    /// error) taken with fused multiply-adds so that it is exact to far below an ulp.
    fn inverse_root_error(y: f64, l2: f64) -> f64 {
        let p = y * y;
        let p_low = y.mul_add(y, -p);
        0.5 * (p.mul_add(l2, -1.0) + p_low * l2)
    }

    /// `inverse_length` over spring lengths of 1 µm to 10 m (log-spaced and jittered): `1/|d|`
    /// within 1.5 ε of the truth (three roundings of ε/2; ε = 2^-52), `1 / sqrt(l2)` within ε.
    #[test]
    fn the_inverse_length_is_within_a_few_ulp() {
        let (mut worst, mut worst_reference) = (0.0_f64, 0.0_f64);
        let mut seed = 3;
        let n = 200_000;
        for i in 0..n {
            let t = (i as f64 + 0.5 * (test_noise(&mut seed) + 1.0)) / n as f64;
            let len = 1e-6 * 1e7_f64.powf(t);
            let l2 = len * len;
            let (inv, _) = inverse_length(l2);
            worst = worst.max(inverse_root_error(inv, l2).abs());
            worst_reference = worst_reference.max(inverse_root_error(1.0 / l2.sqrt(), l2).abs());
        }
        assert!(worst <= 1.5 * f64::EPSILON, "{worst:e}");
        assert!(worst_reference <= f64::EPSILON, "{worst_reference:e}");
        // one rounding more than `1 / sqrt(l2)` shows
        assert!(worst > worst_reference, "{worst:e} {worst_reference:e}");
        println!(
            "max relative error of 1/|d|: {:.3} ε (1 / sqrt(l2): {:.3} ε)",
            worst / f64::EPSILON,
            worst_reference / f64::EPSILON
        );
        // a zero length gives what the coefficient's `l2 > 0.0` masks
        assert_eq!(coefficient::<true>(0.0, 0.0, 0.01, 10.0, 0.1), 0.0);
    }

    #[test]
    fn every_vector_width_gives_the_baseline_forces_bit_for_bit() {
        use crate::spring_runs_wide::Width;
        let c = jittered_tube();
        let mut set = SpringSet::new(&c);
        let mut forces = |width: Width| {
            set.undamped_runs.width = width;
            set.damped_runs.width = width;
            let mut out = vec![DVec3::ZERO; c.len()];
            add_spring_forces(&set, &c.pos, &c.vel, &mut out);
            out
        };
        let baseline = forces(Width::Baseline);
        assert!(baseline.iter().any(|f| f.length() > 1e-3));
        for width in [Width::Avx2, Width::Avx512] {
            if width.available() {
                assert_eq!(forces(width), baseline, "{width:?}");
            } else {
                println!("{width:?}: not on this processor, not compared");
            }
        }
        assert!(Width::detect().available());
    }

    /// The bits of `start` plus the spring forces of `set` on `c`, on the vector unit `width`.
    fn force_bits(
        set: &mut SpringSet,
        c: &Cloth,
        start: &[DVec3],
        width: crate::spring_runs_wide::Width,
    ) -> Vec<u64> {
        set.undamped_runs.width = width;
        set.damped_runs.width = width;
        let mut out = start.to_vec();
        add_spring_forces(set, &c.pos, &c.vel, &mut out);
        out.iter()
            .flat_map(|f| [f.x, f.y, f.z].map(f64::to_bits))
            .collect()
    }

    #[test]
    fn every_width_adds_the_baseline_forces_into_any_values_for_every_tail_length() {
        use crate::spring_runs_wide::Width;
        // grids of 9..=17 columns: row runs (offsets 1 and 2) and shear runs of every tail
        // length 0..8, runs that end at the last point, bending springs undamped
        for columns in 9..=17 {
            let p = SpringParams {
                stiffness: 30.0,
                damping: 0.01,
            };
            let mut c = Cloth::grid(
                columns,
                4,
                DVec3::ZERO,
                DVec3::X * 0.02,
                DVec3::Z * 0.02,
                0.001,
                GridSprings {
                    structural: p,
                    shear: p,
                    bending: SpringParams::new(10.0),
                },
            );
            let mut seed = columns as u64;
            for i in 0..c.len() {
                let jitter = |seed: &mut u64| {
                    DVec3::new(test_noise(seed), test_noise(seed), test_noise(seed))
                };
                c.pos[i] += jitter(&mut seed) * 0.005;
                c.vel[i] = jitter(&mut seed) * 0.2;
            }
            let mut set = SpringSet::new(&c);
            // starting values the padded lanes must leave as they are: -0.0, +0.0, NaN
            let start: Vec<DVec3> = (0..c.len())
                .map(|i| match i % 4 {
                    0 => DVec3::splat(-0.0),
                    1 => DVec3::new(0.0, -0.0, f64::NAN),
                    2 => DVec3::new(1e-3, -2e-3, 0.5),
                    _ => DVec3::new(-0.0, 7.0, 0.0),
                })
                .collect();
            let mut forces = |width| force_bits(&mut set, &c, &start, width);
            let baseline = forces(Width::Baseline);
            for width in [Width::Avx2, Width::Avx512] {
                if width.available() {
                    assert_eq!(forces(width), baseline, "{width:?}, {columns} columns");
                }
            }
        }
    }

    #[test]
    fn points_past_a_tail_keep_their_bits_on_every_width() {
        use crate::spring_runs_wide::Width;
        // runs of 13 springs (a block and a tail of 5) of offsets 1, 2 and 20 on points of their
        // own, so the points past each tail take no update at all: they must keep -0.0 and NaN
        for damping in [0.0, 0.01] {
            let mut c = Cloth::new();
            let mut seed = 3;
            for i in 0..130 {
                let jitter = DVec3::new(test_noise(&mut seed), test_noise(&mut seed), 0.0);
                c.add_point(DVec3::X * (0.01 * i as f64) + jitter * 0.002, 0.001);
                c.vel[i] = jitter;
            }
            let params = SpringParams {
                stiffness: 30.0,
                damping,
            };
            for (first, offset) in [(0, 1), (40, 2), (80, 20)] {
                for j in 0..13 {
                    let (a, b) = (first + j, first + j + offset);
                    c.add_spring_with_rest(a, b, SpringKind::Structural, params, 0.009);
                }
            }
            let mut set = SpringSet::new(&c);
            let start: Vec<DVec3> = (0..c.len())
                .map(|i| DVec3::new(-0.0, if i % 3 == 0 { f64::NAN } else { -0.0 }, 0.0))
                .collect();
            let mut forces = |width| force_bits(&mut set, &c, &start, width);
            let baseline = forces(Width::Baseline);
            let untouched = [14, 15, 55, 93, 94, 95, 113, 114, 115];
            for i in untouched {
                assert_eq!(baseline[3 * i], (-0.0f64).to_bits(), "point {i}");
            }
            for width in [Width::Avx2, Width::Avx512] {
                if width.available() {
                    let got = forces(width);
                    let differ = (0..got.len()).find(|&i| got[i] != baseline[i]);
                    assert_eq!(differ, None, "{width:?}, damping {damping}: f64 {differ:?}");
                }
            }
        }
    }

    #[test]
    fn chunks_of_points_summed_apart_are_the_loop_bit_for_bit() {
        use crate::forces::{add_spring_forces_around, add_spring_forces_in};
        use crate::spring_runs_wide::Width;
        let c = jittered_tube();
        let mut set = SpringSet::new(&c);
        let mut expect = vec![DVec3::ZERO; c.len()];
        add_spring_forces(&set, &c.pos, &c.vel, &mut expect);
        for width in [Width::Baseline, Width::Avx2, Width::Avx512] {
            if !width.available() {
                println!("{width:?}: not on this processor, not compared");
                continue;
            }
            set.undamped_runs.width = width;
            set.damped_runs.width = width;
            // chunk lengths that cut blocks, runs and the offsets anywhere, and the whole
            for chunk in [1, 5, 8, 13, 64, 100, c.len()] {
                let mut out = vec![DVec3::ZERO; c.len()];
                for (k, o) in out.chunks_mut(chunk).enumerate() {
                    add_spring_forces_in(&set, &c.pos, &c.vel, k * chunk, o);
                }
                assert_eq!(out, expect, "{width:?}, chunk {chunk}");
                // each chunk into a buffer of its own whose other points hold any values
                for lo in (0..c.len()).step_by(chunk) {
                    let r = lo..(lo + chunk).min(c.len());
                    let mut own = vec![DVec3::splat(1e3); c.len()];
                    own[r.clone()].fill(DVec3::ZERO);
                    add_spring_forces_around(&set, &c.pos, &c.vel, r.start, r.end, &mut own);
                    assert_eq!(own[r.clone()], expect[r], "{width:?}, chunk {chunk} around");
                }
            }
        }
    }

    #[test]
    fn run_layout_gives_the_textbook_spring_forces() {
        let c = jittered_tube();
        let set = SpringSet::new(&c);
        let mut out = vec![DVec3::ZERO; c.len()];
        add_spring_forces(&set, &c.pos, &c.vel, &mut out);
        let reference = reference_forces(&c);
        let scale = reference.iter().map(|f| f.length()).fold(0.0, f64::max);
        assert!(scale > 1e-3, "the jitter stretches the springs");
        for (i, (f, r)) in out.iter().zip(&reference).enumerate() {
            assert!(
                (*f - *r).length() <= 1e-12 * scale,
                "point {i}: {f} against {r}"
            );
        }
    }

    #[test]
    fn a_regular_tube_is_almost_all_runs_and_hand_added_springs_are_loose() {
        let c = jittered_tube();
        let set = SpringSet::new(&c);
        let runs = [&set.undamped_runs, &set.damped_runs];
        let in_runs: usize = runs.iter().map(|r| r.in_runs()).sum();
        let loose: usize = runs.iter().map(|r| r.loose()).sum();
        assert_eq!(in_runs + loose, c.springs.len());
        // Both classes have runs; the seam springs and the three hand-added ones (offsets no
        // other spring has) are loose.
        assert!(set.undamped_runs.in_runs() > 0 && set.damped_runs.in_runs() > 0);
        assert!(loose >= 3, "{loose}");
        assert!(
            in_runs * 10 >= c.springs.len() * 8,
            "{in_runs} of {}",
            c.springs.len()
        );

        let (pau, _, _) = crate::scenes::pau_tube(183, 48, 0.02);
        let set = SpringSet::new(&pau);
        let in_runs = set.undamped_runs.in_runs() + set.damped_runs.in_runs();
        assert!(
            in_runs * 100 >= pau.springs.len() * 99,
            "{in_runs} of {} springs of the pa'u tube in runs",
            pau.springs.len()
        );
    }

    #[test]
    fn a_spring_of_zero_length_in_a_block_exerts_no_force() {
        let mut c = Cloth::grid(
            12,
            1,
            DVec3::ZERO,
            DVec3::X * 0.1,
            DVec3::Y,
            0.01,
            GridSprings {
                structural: SpringParams {
                    stiffness: 5.0,
                    damping: 0.1,
                },
                shear: SpringParams::new(0.0),
                bending: SpringParams::new(0.0),
            },
        );
        c.pos[4] = c.pos[3];
        c.vel[4] = DVec3::Y;
        let set = SpringSet::new(&c);
        assert!(set.damped_runs.in_runs() >= BLOCK);
        let mut out = vec![DVec3::ZERO; c.len()];
        add_spring_forces(&set, &c.pos, &c.vel, &mut out);
        assert!(out.iter().all(|f| f.is_finite()));
        // Point 3's remaining spring (to 2) is at rest length: no force; point 4's spring to 5
        // is stretched to 0.2 m and pulls it towards 5.
        assert_eq!(out[3], DVec3::ZERO);
        assert!(out[4].x > 0.0);
    }

    #[test]
    fn sorting_puts_the_lower_index_first_and_groups_families() {
        let s = |a, b| Spring {
            a,
            b,
            rest_length: 1.0,
            stiffness: 1.0,
            damping: 0.0,
        };
        let v = sorted([s(5, 4), s(0, 2), s(1, 2), s(2, 3), s(1, 3)].into_iter());
        let pairs: Vec<(u32, u32)> = v.iter().map(|s| (s.a, s.b)).collect();
        assert_eq!(pairs, [(1, 2), (2, 3), (4, 5), (0, 2), (1, 3)]);
        let runs = SpringRuns::new(&v, false);
        assert_eq!(
            (runs.in_runs(), runs.loose()),
            (0, 5),
            "no family reaches a block"
        );
    }
}
