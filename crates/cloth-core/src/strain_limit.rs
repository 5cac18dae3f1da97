//! Strain limiting of the structural springs (Provot 1995, "Deformation constraints in a
//! mass-spring model to describe rigid cloth behavior"): after the springs are projected, every
//! structural spring longer than `(1 + ε) L` is shortened to exactly that, its ends moved in
//! inverse proportion to their masses (a held end does not move).
//!
//! Woven fabric barely stretches under its own weight, so where one constraint iteration leaves
//! a spring a few per cent long (a seat of stress: under the waistband, over a swinging thigh)
//! this pass takes the excess out where it is. It is a unilateral, zero-compliance
//! constraint: below `(1 + ε) L` it does nothing, so the fabric's own stiffness still governs
//! small strains. Gauss-Seidel passes in pairs, in the cloth's order and back (rings from the top
//! down on a skirt and up again: a correction travels down a column in the first pass, and what
//! shortening a spring stretched in the one before it is taken out in the second), as many
//! pairs as [`crate::XpbdSettings::strain_limit_passes`] asks. The springs are stored in an
//! order with the same bits that lets the processor overlap independent springs
//! ([`level_order`]). Left out: the springs with both ends held (no pass moves them) and
//! those at a free point with two or more springs to held points ([`between_held`]: no place
//! of it brings both within the limit).

//!
//! Shortening a spring moves both its ends, so it stretches its neighbours down a column again:
//! a Gauss-Seidel pass carries a correction about one spring, and a column of `n` springs
//! needs about `n` passes. With [`crate::XpbdSettings::strain_limit_chains`] the stretched runs of
//! each **chain** (a column of structural springs, each point hanging from the neighbour one
//! spring nearer the held points along the fabric) are first projected together: the run's
//! linearised constraints `len_k − (1 + ε) L_k = 0` give the tridiagonal system
//! `J W Jᵀ λ = C` (Goldenthal et al. 2007, "Efficient simulation of inextensible cloth", fast
//! projection, restricted to chains), solved exactly in one sweep (Thomas algorithm), so the
//! whole run comes to the limit at once; the Gauss-Seidel passes then take out what is left
//! (springs across the chains, and the linearisation: exact on a straight run, it leaves the two
//! springs at a bend a little long, since it moves the bend point sideways).

use crate::cloth::{Cloth, PointState, Spring, SpringKind};
use crate::tethers::FabricDistance;
use glam::DVec3;

/// The pairs of Gauss-Seidel passes after the first shorten (to the limit) only the springs
/// over this many times the limit: the first pair leaves most springs a hair over it (one
/// constraint iteration leaves most of a skirt just past 0.1 %, so the limit shortens most of
/// them every substep), and taking those out again would cost a full pair each time; what the
/// later pairs are for is the few far over it (on the default skirt, the first rings below the
/// waistband on the hips' capsules). Measured on the default project over 10 s with four pairs
/// after the contact: 3x the limit looks at 39 % fewer springs than the full pairs for the same
/// max (1.14 % against 1.19 %) and p99 (0.31 %); 5x gives p99 0.41 %.
const FOLLOW_UP_TRIGGER: f64 = 3.0;

/// The value [`StrainLimit::touch_up`] leaves in its `moved` at a point it moved that the
/// capsule projection had not pushed (above any count of pushes a contact pass gives).
const TOUCHED_UP: u16 = u16::MAX;

/// One spring's ends and its constants for a limit `ε` and the inverse masses of its ends:
/// all a pass reads of a spring, in one array (40 bytes a spring, where the cloth's `Spring`
/// and the constants were 80: 426 KB for the default skirt's 10,658 springs, within the
/// core's 512 KB L2, against 853 KB).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct LimitConsts {
    /// The spring's two points.
    ends: [u32; 2],
    /// `1 / ((1 + ε) L)²`, 1/m².
    inv_most2: f64,
    /// `((1 + ε) L)²` where a pass may move an end, else infinite (never shortened), m².
    over2: f64,
    /// The ends' shares of a correction, `w_a / (w_a + w_b)` and `w_b / (w_a + w_b)`.
    share: [f64; 2],
}

impl LimitConsts {
    /// The constants of spring `s` for the limit `strain` and inverse masses `w`.
    fn new(s: &Spring, strain: f64, w: &[f64]) -> Self {
        let (wa, wb) = (w[s.a as usize], w[s.b as usize]);
        let wsum = wa + wb;
        let most = (1.0 + strain) * s.rest_length;
        let ends = [s.a, s.b];
        if wsum == 0.0 {
            LimitConsts {
                ends,
                inv_most2: 0.0,
                over2: f64::INFINITY,
                share: [0.0; 2],
            }
        } else {
            LimitConsts {
                ends,
                inv_most2: 1.0 / (most * most),
                over2: most * most,
                share: [wa / wsum, wb / wsum],
            }
        }
    }
}

/// Where `len² / most² − 1` is below this, `most / len` is taken from its series to the cubic
/// term, without a square root or division (relative error under `35/128 e⁴`, 5e-8 at the
/// bound); above, exactly.
const SERIES_BELOW: f64 = 0.02;

/// The structural springs of the Gauss-Seidel passes, their constants and marks.
#[derive(Clone, Debug, Default, PartialEq)]
struct Passes {
    /// The cloth's structural springs, in the passes' order ([`level_order`]), but for those
    /// with both ends held and those in `between`.
    springs: Vec<Spring>,
    /// The structural springs at a free point between held points ([`between_held`]), in
    /// their passes' order: only the first pass of each round looks at them (the limit's
    /// chains too).
    between: Vec<Spring>,
    /// The constants of `between`, as `consts`.
    between_consts: Vec<LimitConsts>,
    /// Each spring's ends and constants for the limit and the masses of the last projection,
    /// in the order of `springs` (the passes read these, not `springs`).
    consts: Vec<LimitConsts>,
    /// Each spring's `((1 + 3 ε) L)²`, the later pairs' trigger ([`FOLLOW_UP_TRIGGER`]),
    /// infinite as `over2` and for a spring at a free point with two or more springs to held
    /// points, m² (apart: only the later pairs read it). Such a point (on a skirt, a ring
    /// between two stitched rows held farther apart than its two springs' limits) cannot bring
    /// both springs to the limit: each later pass shortened one and stretched the other again.
    /// On the default project they were ~1,000 of the 1,116 springs still marked after eight
    /// pairs (one of each two ~1 % over the limit), for no change any figure sees; left to the
    /// first pair the later pairs look at 64 % fewer springs. Since the held points' springs
    /// went to `between` (pinned or attached points) only the first pass looks at them; this
    /// trigger still serves points held by their inverse masses alone.
    follow2: Vec<f64>,
    /// The strain and inverse masses `consts` were computed for (recomputed when either
    /// changes: no division by the masses in the passes).
    consts_key: (f64, Vec<f64>),
    /// Where each point's springs start in `incident`, and the end of the last.
    incident_start: Vec<u32>,
    /// The positions in `springs` of the springs at each point, point after point.
    incident: Vec<u32>,
    /// One bit per spring of `springs`: whether the Gauss-Seidel passes must look at it again
    /// (an end moved since it was last found within the limit). A spring whose ends did not
    /// move is still within the limit, so the passes skip it and give the bits of passes over
    /// every spring.
    dirty: Vec<u64>,
    /// Scratch of the full passes that leave marks, one entry per point: the lowest index of
    /// a spring at it shortened in the pass back ([`StrainLimit::full_pass_back_marked`],
    /// `u32::MAX`: none), or one more than the highest in the pass down
    /// ([`StrainLimit::full_follow_pass_marked`], 0: none); in [`StrainLimit::prepare`], each
    /// free point's number of springs to held points.
    shortened_at: Vec<u32>,
}

/// The structural springs of a cloth, for the strain-limiting pass.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct StrainLimit {
    /// The springs of the Gauss-Seidel passes and their constants (boxed: the integrator's
    /// state stays small).
    gs: Box<Passes>,
    /// The structural springs' chains for the exact projection of their stretched runs.
    chains: Box<Chains>,
    /// Number of held points the chains were built for (a change of point states rebuilds).
    held: usize,
    /// The structural springs with both ends held, left out of the passes: no pass can move
    /// them (on the default skirt 1,168 of 10,658, the stitched rows' springs along them: 11 %
    /// of every pass). Kept to tell when a change of point states frees one of their ends.
    held_pairs: Vec<[u32; 2]>,
}

/// Disjoint chains of structural springs, each from a point down to the end of its column
/// (see the module doc), and the scratch of their solve.
#[derive(Clone, Debug, Default, PartialEq)]
struct Chains {
    /// The points of every chain, chain after chain, top first.
    points: Vec<u32>,
    /// The rest length of the spring from each point to the next in its chain, m (the last
    /// point of a chain has none: 0).
    rest: Vec<f64>,
    /// Where each chain starts in `points`, and the end of the last.
    starts: Vec<u32>,
    /// Scratch, one entry per spring of the longest chain: unit direction down the chain.
    dir: Vec<DVec3>,
    /// Scratch: constraint value `len − (1 + ε) L`, then the multiplier λ.
    c: Vec<f64>,
    /// Scratch: the Thomas algorithm's modified upper diagonal.
    upper: Vec<f64>,
    /// Scratch: the length of each spring of the chain when it was last tested, m.
    len: Vec<f64>,
    /// Scratch: one bit per spring of the chain, whether it is over the limit.
    over: Vec<u64>,
}

impl Chains {
    /// The chains of `cloth`: each point hangs from the structural neighbour nearest the held
    /// points whose rest distance along the fabric is one spring shorter (each point keeps one
    /// such parent and each parent one child, the first in the cloth's order).
    fn new(cloth: &Cloth, springs: &[Spring]) -> Self {
        let depth = FabricDistance::new(cloth);
        let n = cloth.len();
        let mut parent = vec![u32::MAX; n];
        let mut parent_rest = vec![0.0; n];
        let mut child = vec![u32::MAX; n];
        for s in springs {
            let (a, b) = (s.a as usize, s.b as usize);
            let (da, db) = (depth.dist[a], depth.dist[b]);
            if !(da.is_finite() && db.is_finite()) {
                continue;
            }
            // the deeper end hangs from the other when the spring runs down the fabric
            let (up, down) = if db > da { (a, b) } else { (b, a) };
            if (depth.dist[down] - depth.dist[up]) < 0.5 * s.rest_length {
                continue;
            }
            if parent[down] == u32::MAX && child[up] == u32::MAX {
                parent[down] = up as u32;
                parent_rest[down] = s.rest_length;
                child[up] = down as u32;
            }
        }
        let mut out = Chains::default();
        let mut longest = 0;
        for top in 0..n {
            if parent[top] != u32::MAX || child[top] == u32::MAX {
                continue;
            }
            out.starts.push(out.points.len() as u32);
            let mut p = top;
            let mut len = 0;
            loop {
                out.points.push(p as u32);
                let c = child[p];
                if c == u32::MAX {
                    out.rest.push(0.0);
                    break;
                }
                out.rest.push(parent_rest[c as usize]);
                p = c as usize;
                len += 1;
            }
            longest = longest.max(len);
        }
        out.starts.push(out.points.len() as u32);
        out.dir = vec![DVec3::ZERO; longest];
        out.c = vec![0.0; longest];
        out.upper = vec![0.0; longest];
        out.len = vec![0.0; longest];
        out.over = vec![0; longest.div_ceil(64)];
        out
    }

    /// Projects every run of consecutive springs longer than `ratio` × rest length in every
    /// chain onto that length at once (linearised, solved exactly); `w` are inverse masses.
    ///
    /// A chain's springs are tested first without a branch (most are a hair over or under the
    /// limit: a branch on it is one the processor cannot guess), and its runs read from the
    /// mask of those over. A run's solve moves the upper end of the spring after it, which is
    /// tested again; the springs further down are as they were tested, so the runs are those
    /// of testing spring after spring.
    fn project(&mut self, ratio: f64, w: &[f64], pos: &mut [DVec3]) {
        for k in 0..self.starts.len() - 1 {
            let (from, to) = (self.starts[k] as usize, self.starts[k + 1] as usize);
            let springs = to - from - 1;
            let words = springs.div_ceil(64);
            for word in 0..words {
                // the word's bits gathered in a register, not or-ed into memory spring after
                // spring (a chain through the store of each)
                let mut bits = 0u64;
                for s in word * 64..springs.min(word * 64 + 64) {
                    bits |= (self.test(from, s, ratio, w, pos) as u64) << (s % 64);
                }
                self.over[word] = bits;
            }
            let mut i = next_bit(&self.over[..words], 0, true).min(springs);
            while i < springs {
                // a run of stretched springs i..j of this chain
                let j = next_bit(&self.over[..words], i, false).min(springs);
                for s in i..j {
                    let d = pos[self.points[from + s + 1] as usize]
                        - pos[self.points[from + s] as usize];
                    let len = self.len[s];
                    self.dir[s] = d / len;
                    self.c[s] = len - ratio * self.rest[from + s];
                }
                self.solve_run(from, i, j, w, pos);
                if j == springs {
                    break;
                }
                // bit j is clear: set when the spring is over now
                let again = self.test(from, j, ratio, w, pos);
                self.over[j / 64] |= (again as u64) << (j % 64);
                i = next_bit(&self.over[..words], j, true).min(springs);
            }
        }
    }

    /// Whether spring `s` of the chain starting at `from` is over the limit with a movable end,
    /// without a branch; records its length in the scratch.
    #[inline(always)]
    fn test(&mut self, from: usize, s: usize, ratio: f64, w: &[f64], pos: &[DVec3]) -> bool {
        let (a, b) = (
            self.points[from + s] as usize,
            self.points[from + s + 1] as usize,
        );
        let len = (pos[b] - pos[a]).length();
        self.len[s] = len;
        let most = ratio * self.rest[from + s];
        // a NaN length counts as over, as it did when the test branched on `len <= most`
        (w[a] + w[b] != 0.0) & ((len > most) | len.is_nan())
    }

    /// Solves `J W Jᵀ λ = C` over the springs `i..j` of the chain starting at `from` (their
    /// directions and constraint values are in the scratch) and moves its points by
    /// `Δx = −W Jᵀ λ`.
    fn solve_run(&mut self, from: usize, i: usize, j: usize, w: &[f64], pos: &mut [DVec3]) {
        let wp = |s: usize| w[self.points[from + s] as usize];
        // spring s joins points s and s + 1: diagonal w_s + w_{s+1}, off-diagonal between s and
        // s + 1 is −w_{s+1} n_s·n_{s+1}
        let mut prev_upper = 0.0;
        let mut prev_c = 0.0;
        for s in i..j {
            let diag = wp(s) + wp(s + 1);
            let lower = if s > i {
                -wp(s) * self.dir[s - 1].dot(self.dir[s])
            } else {
                0.0
            };
            let denom = diag - lower * prev_upper;
            let upper = if s + 1 < j {
                -wp(s + 1) * self.dir[s].dot(self.dir[s + 1])
            } else {
                0.0
            };
            self.upper[s] = upper / denom;
            self.c[s] = (self.c[s] - lower * prev_c) / denom;
            prev_upper = self.upper[s];
            prev_c = self.c[s];
        }
        for s in (i..j.saturating_sub(1)).rev() {
            self.c[s] -= self.upper[s] * self.c[s + 1];
        }
        // point s (i..=j) is the lower end of spring s − 1 and the upper end of spring s
        for s in i..=j {
            let mut pull = DVec3::ZERO;
            if s > i {
                pull -= self.dir[s - 1] * self.c[s - 1];
            }
            if s < j {
                pull += self.dir[s] * self.c[s];
            }
            let p = self.points[from + s] as usize;
            pos[p] += pull * w[p];
        }
    }
}

/// The index of the first bit at or after `from` in `mask` that is `set` (or clear), or the
/// mask's length in bits when there is none.
fn next_bit(mask: &[u64], from: usize, set: bool) -> usize {
    let flip = if set { 0 } else { !0u64 };
    let mut word = from / 64;
    if word >= mask.len() {
        return mask.len() * 64;
    }
    let mut bits = (mask[word] ^ flip) & (!0u64 << (from % 64));
    loop {
        if bits != 0 {
            return word * 64 + bits.trailing_zeros() as usize;
        }
        word += 1;
        if word == mask.len() {
            return mask.len() * 64;
        }
        bits = mask[word] ^ flip;
    }
}

/// Whether each point of a cloth with point `states` is free with two or more of the
/// structural `springs` to held points. Such a point (on a skirt, a ring between two stitched
/// rows) hangs between held points whose span leaves its two springs no room: the rows are
/// hung at the fabric's distance, so any sideways place the other springs and the contact give
/// the point (on the default skirt 1-2 mm on average in the dance, up to 3.3 mm) stretches both
/// springs, and each pass of the limit shortened one and stretched the other again (one of
/// each two ~1 % over the limit after eight pairs, up to 6.6 % at frame ends). Their springs
/// are in no strain figure (the free skirt starts below the last row) and share no free point
/// with it, so only the first pass of each round shortens them (left out of the limit, they
/// reached 55 % in the dance): on the default skirt 1,314 springs, 12 % of every later pass.
fn between_held(states: &[PointState], springs: &[Spring]) -> Vec<bool> {
    let mut to_held = vec![0u32; states.len()];
    count_springs_to_held(springs, |i| states[i] != PointState::Free, &mut to_held);
    to_held.iter().map(|&k| k >= 2).collect()
}

/// Each free point's number of `springs` to a held point, into `counts` (one a point; `held`
/// tells a held point by its index). [`between_held`] holds by the points' states, the later
/// pairs' trigger ([`StrainLimit::prepare`]) by their inverse masses.
fn count_springs_to_held(springs: &[Spring], held: impl Fn(usize) -> bool, counts: &mut [u32]) {
    counts.fill(0);
    for s in springs {
        let (a, b) = (s.a as usize, s.b as usize);
        counts[a] += (!held(a) && held(b)) as u32;
        counts[b] += (!held(b) && held(a)) as u32;
    }
}

/// `springs` (the cloth's order) in the order of the Gauss-Seidel passes, which gives the same
/// bits as the cloth's order (and its reverse as the reverse): sorted by depth in the pass's
/// dependencies (a spring is one deeper than the deepest spring before it at either of its
/// ends), springs of one depth in the cloth's order. Two springs at one point keep their order,
/// so every point is moved by the same springs in the same order.
///
/// In the cloth's order a skirt's ring comes spring after spring around it (each reading the
/// point the one before wrote), then the springs down from it: the processor waits on each
/// spring around the ring while the springs down, which need only their ring's spring at their
/// top, wait behind the whole ring. Sorted by depth, each spring down follows its ring's spring
/// at its top and runs in the shadow of the next ones around.
fn level_order(springs: Vec<Spring>, points: usize) -> Vec<Spring> {
    let mut at = vec![0u32; points];
    let mut level = Vec::with_capacity(springs.len());
    for s in &springs {
        let (a, b) = (s.a as usize, s.b as usize);
        let l = at[a].max(at[b]) + 1;
        at[a] = l;
        at[b] = l;
        level.push(l);
    }
    let mut order: Vec<usize> = (0..springs.len()).collect();
    order.sort_by_key(|&k| level[k]);
    order.into_iter().map(|k| springs[k]).collect()
}

impl StrainLimit {
    /// The structural springs of `cloth` with a rest length.
    pub(crate) fn new(cloth: &Cloth) -> Self {
        let springs: Vec<Spring> = cloth
            .springs()
            .iter()
            .zip(cloth.spring_kinds())
            .filter(|(s, k)| **k == SpringKind::Structural && s.rest_length > 0.0)
            .map(|(s, _)| *s)
            .collect();
        let states = cloth.states();
        let is_held = |i: u32| states[i as usize] != PointState::Free;
        let held = states.iter().filter(|s| **s != PointState::Free).count();
        // a spring between two held points gets a zero correction in every pass (its ends'
        // inverse masses are 0): left out, every point is moved by the same springs in the
        // same order, so the same bits
        let (held_pairs, springs): (Vec<Spring>, Vec<Spring>) = springs
            .into_iter()
            .partition(|s| is_held(s.a) && is_held(s.b));
        let held_pairs = held_pairs.iter().map(|s| [s.a, s.b]).collect();
        let chains = Box::new(Chains::new(cloth, &springs));
        let between = between_held(states, &springs);
        let (between, springs): (Vec<Spring>, Vec<Spring>) = springs
            .into_iter()
            .partition(|s| between[s.a as usize] || between[s.b as usize]);
        let between = level_order(between, cloth.len());
        // the chains from the cloth's order (each point's parent is the first in it)
        let springs = level_order(springs, cloth.len());
        let mut incident_start = vec![0u32; cloth.len() + 1];
        for s in &springs {
            incident_start[s.a as usize + 1] += 1;
            incident_start[s.b as usize + 1] += 1;
        }
        for i in 0..cloth.len() {
            incident_start[i + 1] += incident_start[i];
        }
        let mut fill = incident_start.clone();
        let mut incident = vec![0u32; 2 * springs.len()];
        for (k, s) in springs.iter().enumerate() {
            for p in [s.a as usize, s.b as usize] {
                incident[fill[p] as usize] = k as u32;
                fill[p] += 1;
            }
        }
        let dirty = vec![0; springs.len().div_ceil(64)];
        Self {
            gs: Box::new(Passes {
                between_consts: vec![LimitConsts::default(); between.len()],
                between,
                consts: vec![LimitConsts::default(); springs.len()],
                follow2: vec![f64::INFINITY; springs.len()],
                consts_key: (f64::NAN, Vec::with_capacity(cloth.len())),
                springs,
                incident_start,
                incident,
                dirty,
                shortened_at: vec![u32::MAX; cloth.len()],
            }),
            chains,
            held,
            held_pairs,
        }
    }

    /// Whether this limit was built for a cloth with `held` held points and these point
    /// `states` (the springs it leaves out still have both ends held).
    pub(crate) fn built_for(&self, held: usize, states: &[PointState]) -> bool {
        let is_held = |i: u32| {
            states
                .get(i as usize)
                .is_some_and(|s| *s != PointState::Free)
        };
        self.held == held
            && self
                .held_pairs
                .iter()
                .all(|&[a, b]| is_held(a) && is_held(b))
    }

    /// Shortens every structural spring longer than `(1 + strain) L` to that length, in up to
    /// `passes` pairs of Gauss-Seidel passes (in the cloth's order and back; the pairs after the
    /// first only the springs longer than `(1 + 3 strain) L`, [`FOLLOW_UP_TRIGGER`]), stopping
    /// when nothing is left that a pass could shorten; `w` are the inverse masses (0 for held
    /// points). No allocation.
    ///
    /// Shortening a spring moves both its ends, so it stretches its neighbours down the column
    /// again: one pair leaves a hanging column well over the limit (on the default skirt 2.6 %
    /// at the 99th percentile for a limit of 0.1 %), each further pair takes a share of that out.
    pub(crate) fn project(
        &mut self,
        strain: f64,
        passes: u32,
        chains: bool,
        w: &[f64],
        pos: &mut [DVec3],
    ) {
        let ratio = 1.0 + strain;
        if chains {
            self.chains.project(ratio, w, pos);
        }
        self.prepare(strain, w);
        // every spring is looked at in the first pass
        self.mark_all();
        let pairs = passes.max(1);
        for pair in 0..pairs {
            // the first pair shortens every spring over the limit, the later ones those far over
            let follow = pair > 0;
            let last = pair + 1 == pairs;
            if pair == 1 {
                // the first pair's pass back marked most springs: the same moves as the marked
                // pass without the marks' bookkeeping
                self.full_follow_pass_marked(pos);
            } else if follow {
                self.pass(true, follow, pos);
            } else {
                // every spring is marked for the first pass: the same moves without the marks
                // (all stay set for the pass back); the springs between held points (which share
                // no free point with the rest) only in this pass
                for c in &self.gs.between_consts {
                    shorten_branchless(c, pos);
                }
                self.full_pass(pos, true);
            }
            if last && !follow {
                // a single pair: every spring is still marked for the pass back, and its marks
                // would serve no further pass: the same moves without them
                self.full_pass(pos, false);
                break;
            }
            if follow {
                self.pass(false, follow, pos);
            } else {
                self.full_pass_back_marked(pos);
            }
            // nothing left to look at: a further pair would shorten nothing
            if self.gs.dirty.iter().all(|&d| d == 0) {
                break;
            }
        }
    }

    /// The touch-up after the last capsule projection of a substep: one pair of passes over
    /// the springs at the points that projection moved (`moved[p] != 0`, its push counts) and
    /// those their shortening marks, shortening only springs over the later pairs' trigger
    /// ([`FOLLOW_UP_TRIGGER`]); `moved[p]` is set to [`TOUCHED_UP`] at every point not pushed that it moves, so the
    /// points to test against the capsules again are those with `moved[p] != 0`. The projection pushes points on a hip or knee out along
    /// the normal and re-stretches the springs the round before had brought to the limit: on
    /// the default skirt at 6 substeps a frame, 1,209 of 3,600 substeps over 10 s ended with a
    /// free spring over 1 %, the projection having added 0.55 points to it on average (the
    /// max, 1.73 %, a ring spring over the knee at 0.31 % before it); 95 with the touch-up.
    /// `strain` and `w` those of the round before. No allocation.
    pub(crate) fn touch_up(
        &mut self,
        strain: f64,
        w: &[f64],
        pos: &mut [DVec3],
        moved: &mut [u16],
    ) {
        self.prepare(strain, w);
        for (at, &m) in self.gs.shortened_at.iter_mut().zip(moved.iter()) {
            *at = (m != 0) as u32;
        }
        self.set_marks(|at, _| at != 0);
        self.pass_recording(true, true, pos, Some(moved));
        self.pass_recording(false, true, pos, Some(moved));
    }

    /// Marks every spring for the next pass.
    fn mark_all(&mut self) {
        self.gs.dirty.fill(!0);
        if let Some(last) = self.gs.dirty.last_mut() {
            let tail = self.gs.springs.len() % 64;
            if tail != 0 {
                *last = (1u64 << tail) - 1;
            }
        }
    }

    /// Computes the springs' constants for the limit `strain` and inverse masses `w`, unless
    /// they are those of the last call. No allocation after the first.
    fn prepare(&mut self, strain: f64, w: &[f64]) {
        let (key_strain, key_w) = &mut self.gs.consts_key;
        if *key_strain == strain && key_w.as_slice() == w {
            return;
        }
        *key_strain = strain;
        key_w.clear();
        key_w.extend_from_slice(w);
        let Passes {
            springs,
            consts,
            follow2,
            shortened_at: held_next,
            ..
        } = &mut *self.gs;
        count_springs_to_held(springs, |i| w[i] == 0.0, held_next);
        for ((c, f2), s) in consts
            .iter_mut()
            .zip(follow2.iter_mut())
            .zip(springs.iter())
        {
            let follow = (1.0 + FOLLOW_UP_TRIGGER * strain) * s.rest_length;
            let between_held = held_next[s.a as usize] >= 2 || held_next[s.b as usize] >= 2;
            *c = LimitConsts::new(s, strain, w);
            *f2 = if c.over2 == f64::INFINITY || between_held {
                f64::INFINITY
            } else {
                follow * follow
            };
        }
        let Passes {
            between,
            between_consts,
            ..
        } = &mut *self.gs;
        for (c, s) in between_consts.iter_mut().zip(between.iter()) {
            *c = LimitConsts::new(s, strain, w);
        }
    }

    /// A Gauss-Seidel pass over every spring, in the cloth's order (`down`) or back, as
    /// [`Self::pass`] makes it with every spring marked, without the marks and without
    /// branching on which are over the limit (a pass of the first pair shortens about half of
    /// them on a skirt, a branch the processor cannot guess): a spring within the limit gets a
    /// zero correction. The first pass, and the pass back of a single pair.
    fn full_pass(&self, pos: &mut [DVec3], down: bool) {
        let consts = &self.gs.consts;
        if down {
            for c in consts {
                shorten_branchless(c, pos);
            }
        } else {
            for c in consts.iter().rev() {
                shorten_branchless(c, pos);
            }
        }
    }

    /// The pass back of the first pair when more pairs follow: every spring (all are marked
    /// after the first pass), as [`Self::pass`] makes it, and the marks it leaves for the next
    /// pair, found after the moves instead of during them: [`Self::pass`] leaves spring `k`
    /// marked when a spring shortened at or after it in the pass (the same or a lower index)
    /// shares an end with it, so with `lowest[p]` the lowest index of a shortened spring at
    /// point `p`, `k` is marked when `lowest[a] <= k` or `lowest[b] <= k`. (Marking the
    /// neighbours of each shortened spring, about half of them, cost more than this scan.)
    fn full_pass_back_marked(&mut self, pos: &mut [DVec3]) {
        let Passes {
            consts,
            shortened_at: lowest,
            ..
        } = &mut *self.gs;
        lowest.fill(u32::MAX);
        for (k, c) in consts.iter().enumerate().rev() {
            // without a branch: about half are shortened
            let shortened = shorten_branchless(c, pos);
            for p in c.ends.map(|e| e as usize) {
                let was = lowest[p];
                lowest[p] = if shortened { k as u32 } else { was };
            }
        }
        self.set_marks(|lowest, k| lowest <= k);
    }

    /// The pass down of the second pair (the first with the later pairs' trigger): every
    /// spring, as [`Self::pass`] makes it from the marks [`Self::full_pass_back_marked`] leaves
    /// (most of the springs: the ~half the pass back shortens mark their neighbours), without
    /// the marks' bookkeeping, and the marks it leaves for the pass back, found after it. An
    /// unmarked spring was within the limit when its ends last moved, so within the trigger:
    /// this pass leaves it as `pass` does. `pass` down leaves spring `k` marked when a spring
    /// shortened at or after it (an index `>= k`) shares an end with it, so with
    /// `highest[p]` one more than the highest index of a shortened spring at point `p`, `k` is
    /// marked when `highest[a] > k` or `highest[b] > k`. Few springs are over the trigger:
    /// the branch is well guessed.
    fn full_follow_pass_marked(&mut self, pos: &mut [DVec3]) {
        let gs = &mut *self.gs;
        // highest[p]: gs.shortened_at[p]
        gs.shortened_at.fill(0);
        for (k, (c, &f2)) in gs.consts.iter().zip(&gs.follow2).enumerate() {
            if limit_spring(c, f2, pos) {
                for p in c.ends {
                    gs.shortened_at[p as usize] = k as u32 + 1;
                }
            }
        }
        self.set_marks(|highest, k| highest > k);
    }

    /// Sets the mark of every spring `k` from the scratch `shortened_at` of its two ends:
    /// marked when `marked(shortened_at[end], k)` holds for either end.
    fn set_marks(&mut self, marked: impl Fn(u32, u32) -> bool) {
        let Passes {
            consts,
            dirty,
            shortened_at,
            ..
        } = &mut *self.gs;
        for (w, (word, chunk)) in dirty.iter_mut().zip(consts.chunks(64)).enumerate() {
            let mut bits = 0u64;
            for (bit, c) in chunk.iter().enumerate() {
                let k = (w * 64 + bit) as u32;
                let [a, b] = c.ends.map(|e| e as usize);
                // both ends tested, without a branch between them
                let m = marked(shortened_at[a], k) | marked(shortened_at[b], k);
                bits |= (m as u64) << bit;
            }
            *word = bits;
        }
    }

    /// One Gauss-Seidel pass of the limit over the springs marked in `dirty` (those over the
    /// later pairs' trigger when `follow`), in the cloth's order (`down`) or back: each is
    /// cleared as it is looked at, and when it is shortened the springs at its two ends are
    /// marked (those ahead in this pass are looked at in it, those behind in the next), so the
    /// pass moves every point as a pass over all springs does.
    fn pass(&mut self, down: bool, follow: bool, pos: &mut [DVec3]) {
        self.pass_recording(down, follow, pos, None);
    }

    /// [`Self::pass`], with `moved` ([`Self::touch_up`]) setting `moved[p]` to [`TOUCHED_UP`]
    /// at every end not pushed of a spring it shortens.
    #[inline(always)]
    fn pass_recording(
        &mut self,
        down: bool,
        follow: bool,
        pos: &mut [DVec3],
        mut moved: Option<&mut [u16]>,
    ) {
        let Passes {
            consts,
            follow2,
            incident_start,
            incident,
            dirty,
            ..
        } = &mut *self.gs;
        let words = dirty.len();
        for step in 0..words {
            let word = if down { step } else { words - 1 - step };
            // the word's marks in a register while none is added (most springs looked at are
            // within the trigger): taken out of `dirty`, the marks a shortening sets in it
            // taken in again, what is left (behind the pass) put back at the end
            let mut marks = std::mem::take(&mut dirty[word]);
            let mut ahead = !0u64;
            loop {
                let bits = marks & ahead;
                if bits == 0 {
                    break;
                }
                let bit = if down {
                    bits.trailing_zeros()
                } else {
                    63 - bits.leading_zeros()
                };
                marks &= !(1u64 << bit);
                ahead = if down {
                    (!0u64).checked_shl(bit + 1).unwrap_or(0)
                } else {
                    (1u64 << bit) - 1
                };
                let k = word * 64 + bit as usize;
                let c = &consts[k];
                let bound = if follow { follow2[k] } else { c.over2 };
                if limit_spring(c, bound, pos) {
                    for p in c.ends.map(|e| e as usize) {
                        if let Some(moved) = moved.as_deref_mut() {
                            // a pushed point keeps its count
                            if moved[p] == 0 {
                                moved[p] = TOUCHED_UP;
                            }
                        }
                        let (from, to) = (incident_start[p], incident_start[p + 1]);
                        for &k in &incident[from as usize..to as usize] {
                            dirty[k as usize / 64] |= 1u64 << (k % 64);
                        }
                    }
                    marks |= std::mem::take(&mut dirty[word]);
                }
            }
            dirty[word] = marks;
        }
    }
}

/// Shortens spring `s` to `(1 + ε) L` when it is longer than that, as [`limit_spring`] does,
/// without a branch: a spring within the limit gets a zero correction. Whether it was over.
///
/// The correction is kept or zeroed by a bit mask: written as a choice, the compiler made it a
/// branch (its bound is a load), which a pass of the first pair cannot guess (about half the
/// springs are over). Always inlined: it was a call per spring.
#[inline(always)]
fn shorten_branchless(c: &LimitConsts, pos: &mut [DVec3]) -> bool {
    let [a, b] = c.ends.map(|e| e as usize);
    let d = pos[a] - pos[b];
    let len2 = d.length_squared();
    let over = len2 > c.over2;
    // +0.0 where not over, as `if over { f } else { 0.0 }`
    let f = f64::from_bits(correction(len2, c).to_bits() & (over as u64).wrapping_neg());
    pos[a] += d * (c.share[0] * f);
    pos[b] -= d * (c.share[1] * f);
    over
}

/// Shortens the spring of `c` to `(1 + ε) L` when its squared length is over `bound` (its
/// `over2`, or the later pairs' trigger), its ends moved by their shares of the correction;
/// whether it did.
#[inline]
fn limit_spring(c: &LimitConsts, bound: f64, pos: &mut [DVec3]) -> bool {
    let [a, b] = c.ends.map(|e| e as usize);
    let d = pos[a] - pos[b];
    let len2 = d.length_squared();
    if len2 <= bound {
        return false;
    }
    let f = correction(len2, c);
    pos[a] += d * (c.share[0] * f);
    pos[b] -= d * (c.share[1] * f);
    true
}

/// `most / len − 1` of a spring of squared length `len2` (`c`: its constants), the factor of
/// its correction: `Δx_a = −w_a/(w_a + w_b) (len − most) d/len = w_a/(w_a + w_b) (most/len − 1) d`.
/// Near the limit `most / len` comes from its series in `e = len²/most² − 1`.
#[inline]
fn correction(len2: f64, c: &LimitConsts) -> f64 {
    let e = len2 * c.inv_most2 - 1.0;
    let ratio = if e < SERIES_BELOW {
        1.0 + e * (-0.5 + e * (0.375 - 0.3125 * e))
    } else {
        1.0 / (len2 * c.inv_most2).sqrt()
    };
    ratio - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth::SpringParams;

    #[test]
    fn a_spring_past_the_limit_is_shortened_to_it_by_mass_and_one_within_is_kept() {
        let mut c = Cloth::new();
        for x in [0.0, 1.2, 2.2] {
            c.add_point(DVec3::new(x, 0.0, 0.0), 1.0);
        }
        let p = SpringParams {
            stiffness: 10.0,
            damping: 0.0,
        };
        c.add_spring_with_rest(0, 1, SpringKind::Structural, p, 1.0);
        c.add_spring_with_rest(1, 2, SpringKind::Structural, p, 1.0);
        c.add_spring_with_rest(0, 2, SpringKind::Bending, p, 1.0);
        let mut sl = StrainLimit::new(&c);
        assert_eq!(sl.gs.springs.len(), 2);
        // point 0 held: the first spring moves point 1 alone, from 1.2 to 1.1
        let w = [0.0, 1.0, 1.0];
        let mut pos = c.positions().to_vec();
        sl.project(0.1, 1, false, &w, &mut pos);
        assert!((pos[1].x - 1.1).abs() < 1e-12, "{}", pos[1].x);
        // then 1-2 is 1.1 long, at the limit: kept (the bending spring is not limited)
        assert!((pos[2].x - 2.2).abs() < 1e-12);
    }

    /// A column of `springs` springs of 0.1 m hanging from a pinned top, every spring 0.3 % long
    /// (as gravity leaves a column under one iteration), bent by 17° halfway down.
    fn stretched_column(springs: u32) -> (Cloth, Vec<f64>, Vec<DVec3>) {
        let mut c = Cloth::new();
        let p = SpringParams {
            stiffness: 10.0,
            damping: 0.0,
        };
        let mut x = DVec3::ZERO;
        for k in 0..=springs {
            c.add_point(x, 0.01);
            let dir = if k < springs / 2 {
                DVec3::NEG_Y
            } else {
                DVec3::new(0.3, -1.0, 0.0).normalize()
            };
            x += dir * 0.1003;
        }
        for k in 0..springs {
            c.add_spring_with_rest(k, k + 1, SpringKind::Structural, p, 0.1);
        }
        c.pin(0);
        let w: Vec<f64> = (0..c.len())
            .map(|i| if i == 0 { 0.0 } else { 100.0 })
            .collect();
        let pos = c.positions().to_vec();
        (c, w, pos)
    }

    fn worst_strain(c: &Cloth, pos: &[DVec3]) -> f64 {
        c.springs()
            .iter()
            .map(|s| (pos[s.a as usize] - pos[s.b as usize]).length() / s.rest_length - 1.0)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn a_column_is_one_chain_from_its_held_top() {
        let (c, ..) = stretched_column(20);
        let sl = StrainLimit::new(&c);
        assert_eq!(sl.chains.starts, vec![0, 21]);
        assert_eq!(sl.chains.points, (0..21).collect::<Vec<u32>>());
        assert!(sl.chains.rest[..20].iter().all(|&r| r == 0.1));
    }

    #[test]
    fn next_bit_finds_the_first_set_or_clear_bit_across_words() {
        // bit 63 of the first word, bits 64 and 66 of the second
        let mask = [1u64 << 63, 0b101];
        assert_eq!(next_bit(&mask, 0, true), 63);
        assert_eq!(next_bit(&mask, 0, false), 0);
        assert_eq!(next_bit(&mask, 63, false), 65);
        assert_eq!(next_bit(&mask, 64, true), 64);
        assert_eq!(next_bit(&mask, 65, true), 66);
        assert_eq!(next_bit(&mask, 67, true), 128);
        assert_eq!(next_bit(&[], 0, true), 0);
    }

    #[test]
    fn the_chain_solve_brings_a_stretched_column_near_the_limit_in_one_pass() {
        let (c, w, start) = stretched_column(20);
        let mut sl = StrainLimit::new(&c);
        let limit = 0.001;
        // Gauss-Seidel alone: one pair of passes leaves the column over the limit
        let mut gs = start.clone();
        sl.project(limit, 1, false, &w, &mut gs);
        let gs_worst = worst_strain(&c, &gs);
        assert!(gs_worst > 0.0025, "{gs_worst}");
        // the chain solve alone: exact on the straight parts; at the bend the linearised step
        // moves the bend point sideways and leaves its two springs long (also on a column of
        // more springs than a word of the mask of those over)
        for springs in [20, 150] {
            let (c, w, mut chain) = stretched_column(springs);
            let mut sl = StrainLimit::new(&c);
            sl.chains.project(1.0 + limit, &w, &mut chain);
            let bend = springs as usize / 2;
            for (k, s) in c.springs().iter().enumerate() {
                let e = (chain[s.a as usize] - chain[s.b as usize]).length() / s.rest_length - 1.0;
                if k == bend - 1 || k == bend {
                    // the bend point's sideways step grows with the run: 20 % at 150 springs
                    assert!(
                        springs > 20 || e < 0.006,
                        "{springs} springs, spring {k}: {e}"
                    );
                } else {
                    assert!(
                        (e - limit).abs() < 1e-9,
                        "{springs} springs, spring {k}: {e}"
                    );
                }
            }
        }
        // with the Gauss-Seidel pair after it, the column is within a tenth of a per cent of
        // the limit, several times nearer than the passes alone
        let mut both = start.clone();
        sl.project(limit, 1, true, &w, &mut both);
        let worst = worst_strain(&c, &both);
        assert!(
            worst < limit + 1e-3 && worst < gs_worst / 2.0,
            "{worst} vs {gs_worst}"
        );
        // the pinned top did not move
        assert_eq!(both[0], start[0]);
    }

    #[test]
    fn more_pairs_of_passes_take_out_more_and_stop_when_nothing_is_over() {
        let (c, w, start) = stretched_column(20);
        let mut sl = StrainLimit::new(&c);
        let mut one = start.clone();
        sl.project(0.001, 1, false, &w, &mut one);
        let mut eight = start.clone();
        sl.project(0.001, 8, false, &w, &mut eight);
        assert!(worst_strain(&c, &eight) < worst_strain(&c, &one));
        // within the limit already: sixteen pairs change nothing
        let mut slack = start.clone();
        sl.project(0.05, 16, true, &w, &mut slack);
        assert_eq!(slack, start);
    }

    /// Four points of 1 kg at `x` along the x axis, joined in a row by structural springs of
    /// rest length 1 m.
    fn row(x: [f64; 4]) -> Cloth {
        let mut c = Cloth::new();
        for x in x {
            c.add_point(DVec3::new(x, 0.0, 0.0), 1.0);
        }
        let p = SpringParams {
            stiffness: 10.0,
            damping: 0.0,
        };
        for k in 0..3 {
            c.add_spring_with_rest(k, k + 1, SpringKind::Structural, p, 1.0);
        }
        c
    }

    #[test]
    fn the_touch_up_shortens_the_springs_far_over_at_the_pushed_points() {
        // a row 0-1-2-3 of springs of rest 1: 1 pushed (as a capsule projection would) so
        // that 0-1 is 10 % long; 2-3 is 10 % long too, at no pushed point
        let c = row([0.0, 1.1, 2.1, 3.2]);
        let mut sl = StrainLimit::new(&c);
        let w = [1.0; 4];
        let mut pos = c.positions().to_vec();
        let mut moved = [0, 1, 0, 0];
        sl.touch_up(0.02, &w, &mut pos, &mut moved);
        // 0-1 (over the trigger, 6 %) shortened to the limit 1.02 by equal shares
        assert!((pos[0].x - 0.04).abs() < 1e-6, "{}", pos[0].x);
        assert!((pos[1].x - 1.06).abs() < 1e-6, "{}", pos[1].x);
        assert_eq!(moved, [TOUCHED_UP, 1, 0, 0]);
        // 1-2, 1.04 long after it, within the trigger: kept, so 2-3 was never looked at
        assert_eq!(pos[2..], c.positions()[2..]);
    }

    #[test]
    fn the_later_pairs_leave_a_point_between_held_points_to_the_first() {
        // 0 and 2 held 2.5 apart, 1 free between them on springs of rest 1: both springs cannot
        // be within the limit; 3 hangs free from 2 on a spring 10 % long
        let c = point_between_two();
        let w = [0.0, 1.0, 0.0, 1.0];
        // the first pair moved the point between, the later ones left it there; the free end
        // with one held neighbour is brought to the limit by the first pair
        first_and_later_pairs(&c, &w, 8, false);
    }

    /// Four points on a line at x = 0, 1.25, 2.5, 3.6 ([`row`]): with 0 and 2 held, no place
    /// of 1 brings both its springs within the limit, and 3 hangs from 2 on a spring 10 % long.
    fn point_between_two() -> Cloth {
        row([0.0, 1.25, 2.5, 3.6])
    }

    /// Projects `c` from its positions with one pair and with `pairs`: the point between held
    /// points 0 and 2 of [`point_between_two`] moved by the first and left there by the later,
    /// the free end 3 brought to the limit.
    fn first_and_later_pairs(c: &Cloth, w: &[f64], pairs: u32, chains: bool) {
        let mut sl = StrainLimit::new(c);
        let mut one = c.positions().to_vec();
        sl.project(0.001, 1, chains, w, &mut one);
        let mut more = c.positions().to_vec();
        sl.project(0.001, pairs, chains, w, &mut more);
        assert_ne!(one[1], c.positions()[1]);
        assert_eq!(more[1], one[1]);
        assert!((more[3].x - 2.5 - 1.001).abs() < 1e-9, "{}", more[3].x);
    }

    #[test]
    fn a_free_point_between_held_points_is_limited_in_the_first_pass_of_a_round_only() {
        let mut c = point_between_two();
        c.pin(0);
        c.pin(2);
        let sl = StrainLimit::new(&c);
        assert_eq!(
            sl.gs.springs.len(),
            1,
            "the spring from 2 to 3 in every pass"
        );
        assert_eq!(sl.gs.between.len(), 2);
        // the chain and the first pass moved the point between, the later passes left it
        first_and_later_pairs(&c, &[0.0, 1.0, 0.0, 1.0], 4, true);
    }

    /// The Gauss-Seidel pairs over every spring in every pass, the later pairs with the
    /// follow-up trigger, stopping after a pair that shortened nothing.
    fn passes_over_all(sl: &StrainLimit, passes: u32, pos: &mut [DVec3]) {
        for pair in 0..passes {
            let follow = pair > 0;
            let mut any = false;
            let bound = |(c, f2): (&LimitConsts, &f64)| if follow { *f2 } else { c.over2 };
            for c in sl.gs.consts.iter().zip(&sl.gs.follow2) {
                any |= limit_spring(c.0, bound(c), pos);
            }
            for c in sl.gs.consts.iter().zip(&sl.gs.follow2).rev() {
                any |= limit_spring(c.0, bound(c), pos);
            }
            if !any {
                break;
            }
        }
    }

    /// A 9 x 12 grid of 0.1 m cells (more than 64 structural springs: several words), top row
    /// pinned, every point moved by a different amount: the cloth, inverse masses, positions.
    fn stretched_grid() -> (Cloth, Vec<f64>, Vec<DVec3>) {
        let c = Cloth::hanging_grid(9, 12);
        let w: Vec<f64> = (0..c.len())
            .map(|i| if i < 9 { 0.0 } else { 100.0 })
            .collect();
        let start: Vec<DVec3> = c
            .positions()
            .iter()
            .enumerate()
            .map(|(i, x)| {
                let t = i as f64;
                *x + DVec3::new((t * 0.7).sin(), (t * 1.3).cos() - 0.5, (t * 0.4).sin()) * 0.004
            })
            .collect();
        (c, w, start)
    }

    #[test]
    fn passes_over_the_marked_springs_give_the_bits_of_passes_over_all() {
        let (c, w, start) = stretched_grid();
        let mut sl = StrainLimit::new(&c);
        assert!(sl.gs.springs.len() > 128);
        for passes in [1, 2, 5, 16] {
            let mut marked = start.clone();
            sl.project(0.001, passes, false, &w, &mut marked);
            let mut all = start.clone();
            passes_over_all(&sl, passes, &mut all);
            assert_eq!(marked, all, "{passes} pairs");
            assert_ne!(marked, start);
        }
    }

    /// Runs the marked pass (`down`, `follow`) on `marked` and `full` (the full pass that stands
    /// for it) on a copy: the same positions and marks, some springs but not all left marked.
    fn assert_full_pass_as_marked(
        marked: &mut StrainLimit,
        pos: &mut Vec<DVec3>,
        (down, follow): (bool, bool),
        full: fn(&mut StrainLimit, &mut [DVec3]),
    ) {
        let mut scanned = marked.clone();
        let mut pos_scanned = pos.clone();
        let before = pos.clone();
        marked.pass(down, follow, pos);
        full(&mut scanned, &mut pos_scanned);
        assert_ne!(*pos, before, "the pass moved points");
        assert_eq!(*pos, pos_scanned);
        assert_eq!(marked.gs.dirty, scanned.gs.dirty);
        let set: u32 = scanned.gs.dirty.iter().map(|d| d.count_ones()).sum();
        assert!(
            set > 0 && (set as usize) < scanned.gs.springs.len(),
            "{set}"
        );
    }

    #[test]
    fn the_full_passes_of_the_first_two_pairs_leave_the_marks_of_the_marked_passes() {
        let (c, w, start) = stretched_grid();
        let mut sl = StrainLimit::new(&c);
        sl.prepare(0.001, &w);
        sl.mark_all();
        let mut pos = start.clone();
        sl.full_pass(&mut pos, true);
        // the first pair's pass back over every spring, then the second pair's pass down
        let back = (false, false);
        assert_full_pass_as_marked(&mut sl, &mut pos, back, StrainLimit::full_pass_back_marked);
        let down = (true, true);
        assert_full_pass_as_marked(
            &mut sl,
            &mut pos,
            down,
            StrainLimit::full_follow_pass_marked,
        );
    }

    #[test]
    fn the_springs_between_held_points_are_left_out_of_the_passes() {
        let (c, w, start) = stretched_grid();
        let sl = StrainLimit::new(&c);
        let structural = c
            .spring_kinds()
            .iter()
            .filter(|k| **k == SpringKind::Structural)
            .count();
        // the pinned top row's 8 springs along it
        assert_eq!(sl.gs.springs.len(), structural - 8);
        assert!(
            sl.gs
                .springs
                .iter()
                .all(|s| w[s.a as usize] + w[s.b as usize] > 0.0)
        );
        let held = c
            .states()
            .iter()
            .filter(|s| **s != PointState::Free)
            .count();
        assert!(sl.built_for(held, c.states()));
        // passes with them too (each given a zero correction) move every point as without
        let mut all = sl.clone();
        all.gs.springs = level_order(
            c.springs()
                .iter()
                .zip(c.spring_kinds())
                .filter(|(_, k)| **k == SpringKind::Structural)
                .map(|(s, _)| *s)
                .collect(),
            c.len(),
        );
        let n = all.gs.springs.len();
        all.gs.consts = vec![LimitConsts::default(); n];
        all.gs.follow2 = vec![f64::INFINITY; n];
        all.prepare(0.001, &w);
        let mut without = sl.clone();
        without.prepare(0.001, &w);
        // the branch-free passes (a zero correction added where not over), down and back
        let (mut a, mut b) = (start.clone(), start.clone());
        for down in [true, false, true] {
            without.full_pass(&mut a, down);
            all.full_pass(&mut b, down);
        }
        assert_eq!(a, b);
        assert_ne!(a, start);
    }

    #[test]
    fn the_passes_order_gives_the_bits_of_the_cloths_order() {
        let (c, w, start) = stretched_grid();
        let sl = StrainLimit::new(&c);
        let mut cloth_order = sl.clone();
        cloth_order.gs.springs = c
            .springs()
            .iter()
            .zip(c.spring_kinds())
            .filter(|(s, k)| {
                **k == SpringKind::Structural && (w[s.a as usize] + w[s.b as usize]) > 0.0
            })
            .map(|(s, _)| *s)
            .collect();
        assert_ne!(cloth_order.gs.springs, sl.gs.springs, "the order changed");
        let (mut sorted, mut plain) = (sl, cloth_order);
        sorted.prepare(0.001, &w);
        plain.prepare(0.001, &w);
        for passes in [1, 3] {
            let mut a = start.clone();
            passes_over_all(&sorted, passes, &mut a);
            let mut b = start.clone();
            passes_over_all(&plain, passes, &mut b);
            assert_eq!(a, b, "{passes} pairs");
            assert_ne!(a, start);
        }
    }

    #[test]
    fn near_the_limit_the_series_shortens_a_spring_to_it_within_a_millionth() {
        let c = LimitConsts {
            ends: [0, 1],
            inv_most2: 1.0 / (1.001f64 * 1.001),
            over2: 1.001 * 1.001,
            share: [0.25, 0.75],
        };
        let follow2 = 1.003 * 1.003;
        // 0.2 % to 2.4 % over the rest length (the series up to e = 5 %), and 30 % (exact)
        for len in [1.002, 1.01, 1.024, 1.3] {
            let mut pos = [DVec3::ZERO, DVec3::new(len, 0.0, 0.0)];
            assert!(limit_spring(&c, c.over2, &mut pos));
            let after = (pos[1] - pos[0]).length();
            assert!((after / 1.001 - 1.0).abs() < 1e-6, "{len}: {after}");
            // the ends moved by their shares: a quarter and three quarters of the correction
            assert!((pos[0].x / (len - after) - 0.25).abs() < 1e-6, "{len}");
        }
        // between the limit and the later pairs' trigger: only the first pair shortens
        let mut pos = [DVec3::ZERO, DVec3::new(1.002, 0.0, 0.0)];
        assert!(!limit_spring(&c, follow2, &mut pos));
    }
}
