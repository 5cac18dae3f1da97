//! Implicit body shape: lofted superellipse cross-sections along straight axes, joined by a
//! smooth minimum. Geometry only; the skeleton and the mesh are built from it in `parametric`.
//!
//! Each [`Loft`] is a generalised cylinder: along its axis (parameter `t` in 0..1) it has a
//! cross-section that is a superellipse with a half width `a` along the loft's `u` axis and
//! half depths `bf` (towards +v) and `bb` (towards -v), smoothly interpolated between stations.
//! The field of a loft is an approximate signed distance (m, negative inside).

use glam::{DVec2, DVec3};

/// One cross-section of a loft at axis parameter `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Station {
    /// Axis parameter, 0 at the loft's start, 1 at its end.
    pub t: f64,
    /// Half width along `u` (m).
    pub a: f64,
    /// Half depth towards +v (m).
    pub bf: f64,
    /// Half depth towards -v (m).
    pub bb: f64,
    /// Superellipse exponent (2 = ellipse, larger = boxier).
    pub n: f64,
    /// Offset of the section centre along `u` (m).
    pub cu: f64,
    /// Offset of the section centre along `v` (m).
    pub cv: f64,
}

impl Station {
    /// An elliptical station centred on the axis.
    pub fn ellipse(t: f64, a: f64, bf: f64, bb: f64) -> Self {
        Self {
            t,
            a,
            bf,
            bb,
            n: 2.0,
            cu: 0.0,
            cv: 0.0,
        }
    }
    /// The same station with superellipse exponent `n`.
    pub fn with_n(mut self, n: f64) -> Self {
        self.n = n;
        self
    }
    /// The same station with its centre moved by (`cu`, `cv`) (m).
    pub fn offset(mut self, cu: f64, cv: f64) -> Self {
        self.cu = cu;
        self.cv = cv;
        self
    }
}

/// Perimeter (m) of a section with half width `a` and half depths `bf`, `bb`, exponent `n`,
/// by summing 512 chords.
pub fn section_perimeter(a: f64, bf: f64, bb: f64, n: f64) -> f64 {
    let k = 512;
    let point = |i: usize| {
        let th = i as f64 / k as f64 * std::f64::consts::TAU;
        let (s, c) = th.sin_cos();
        let e = 2.0 / n;
        let x = a * c.signum() * c.abs().powf(e);
        let b = if s >= 0.0 { bf } else { bb };
        let y = b * s.signum() * s.abs().powf(e);
        DVec2::new(x, y)
    };
    (0..k).map(|i| (point(i + 1) - point(i)).length()).sum()
}

/// A station whose perimeter equals `girth` (m), with the shape ratios `bf/a` and `bb/a`.
pub fn girth_station(t: f64, girth: f64, ratio_front: f64, ratio_back: f64, n: f64) -> Station {
    let unit = section_perimeter(1.0, ratio_front, ratio_back, n);
    let a = girth / unit;
    Station {
        t,
        a,
        bf: a * ratio_front,
        bb: a * ratio_back,
        n,
        cu: 0.0,
        cv: 0.0,
    }
}

/// Monotone piecewise-cubic (Fritsch–Carlson) interpolation of `ys` at `ts` (strictly
/// increasing), evaluated at `t` (clamped to the range). No overshoot between stations.
fn pchip(ts: &[f64], ys: &[f64], slopes: &[f64], t: f64) -> f64 {
    let n = ts.len();
    if n == 1 || t <= ts[0] {
        return ys[0];
    }
    if t >= ts[n - 1] {
        return ys[n - 1];
    }
    let mut i = 0;
    while i + 2 < n && t > ts[i + 1] {
        i += 1;
    }
    let h = ts[i + 1] - ts[i];
    let s = (t - ts[i]) / h;
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    h00 * ys[i] + h10 * h * slopes[i] + h01 * ys[i + 1] + h11 * h * slopes[i + 1]
}

fn pchip_slopes(ts: &[f64], ys: &[f64]) -> Vec<f64> {
    let n = ts.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let d: Vec<f64> = (0..n - 1)
        .map(|i| (ys[i + 1] - ys[i]) / (ts[i + 1] - ts[i]))
        .collect();
    let mut m = vec![0.0; n];
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for i in 1..n - 1 {
        if d[i - 1] * d[i] <= 0.0 {
            m[i] = 0.0;
        } else {
            let w1 = 2.0 * (ts[i + 1] - ts[i]) + (ts[i] - ts[i - 1]);
            let w2 = (ts[i + 1] - ts[i]) + 2.0 * (ts[i] - ts[i - 1]);
            m[i] = (w1 + w2) / (w1 / d[i - 1] + w2 / d[i]);
        }
    }
    // Keep the end slopes from overshooting.
    for (k, j) in [(0usize, 0usize), (n - 1, n - 2)] {
        if m[k] * d[j] < 0.0 {
            m[k] = 0.0;
        }
    }
    m
}

/// A lofted body part: the straight axis `start`→`end` and its cross-sections.
#[derive(Clone, Debug)]
pub struct Loft {
    /// Start of the axis (t = 0), m.
    pub start: DVec3,
    /// Unit axis direction.
    w: DVec3,
    /// Unit width direction (perpendicular to `w`).
    u: DVec3,
    /// Unit depth direction (`w × u`, or as given).
    v: DVec3,
    len: f64,
    ts: Vec<f64>,
    /// Per-parameter values and slopes: a, bf, bb, n, cu, cv.
    vals: [Vec<f64>; 6],
    slopes: [Vec<f64>; 6],
    /// Bounding box of the part (m).
    pub bbox: (DVec3, DVec3),
    /// Optional cut plane: the part keeps `y >= cut_y` (flat soles).
    pub cut_y: Option<f64>,
}

impl Loft {
    /// A loft from `start` to `end`; `u_hint` gives the width direction (made perpendicular to the
    /// axis), `v` completes the frame as `u × w` so that for a vertical axis (+y) and `u = +x`,
    /// `v = +z` (the front).
    pub fn new(start: DVec3, end: DVec3, u_hint: DVec3, stations: &[Station]) -> Self {
        let axis = end - start;
        let len = axis.length();
        let w = axis / len;
        let u = (u_hint - w * u_hint.dot(w)).normalize();
        let v = u.cross(w);
        let ts: Vec<f64> = stations.iter().map(|s| s.t).collect();
        let get = |f: fn(&Station) -> f64| stations.iter().map(f).collect::<Vec<f64>>();
        let vals = [
            get(|s| s.a),
            get(|s| s.bf),
            get(|s| s.bb),
            get(|s| s.n),
            get(|s| s.cu),
            get(|s| s.cv),
        ];
        let slopes = [
            pchip_slopes(&ts, &vals[0]),
            pchip_slopes(&ts, &vals[1]),
            pchip_slopes(&ts, &vals[2]),
            pchip_slopes(&ts, &vals[3]),
            pchip_slopes(&ts, &vals[4]),
            pchip_slopes(&ts, &vals[5]),
        ];
        let rmax = stations
            .iter()
            .map(|s| s.a.max(s.bf).max(s.bb) + s.cu.abs().max(s.cv.abs()))
            .fold(0.0, f64::max);
        let lo = start.min(end) - DVec3::splat(rmax);
        let hi = start.max(end) + DVec3::splat(rmax);
        Self {
            start,
            w,
            u,
            v,
            len,
            ts,
            vals,
            slopes,
            bbox: (lo, hi),
            cut_y: None,
        }
    }

    /// Keeps only the part above the plane y = `y` (m).
    pub fn with_cut_y(mut self, y: f64) -> Self {
        self.cut_y = Some(y);
        self.bbox.0.y = self.bbox.0.y.max(y);
        self
    }

    /// Axis length (m).
    pub fn length(&self) -> f64 {
        self.len
    }

    /// Axis parameter of the foot of the perpendicular from `p` (not clamped).
    pub fn param(&self, p: DVec3) -> f64 {
        (p - self.start).dot(self.w) / self.len
    }

    fn section(&self, t: f64) -> [f64; 6] {
        let mut out = [0.0; 6];
        for (k, o) in out.iter_mut().enumerate() {
            *o = pchip(&self.ts, &self.vals[k], &self.slopes[k], t);
        }
        out
    }

    /// Approximate signed distance from `p` to the part's surface (m, negative inside).
    pub fn field(&self, p: DVec3) -> f64 {
        let d = p - self.start;
        let s = d.dot(self.w);
        let t = s / self.len;
        let tc = t.clamp(0.0, 1.0);
        let [a, bf, bb, n, cu, cv] = self.section(tc);
        let x = d.dot(self.u) - cu;
        let y = d.dot(self.v) - cv;
        let b = if y >= 0.0 { bf } else { bb };
        let q = (x * x + y * y).sqrt();
        let side = if q < 1e-12 {
            -a.min(b)
        } else {
            let rho = if n == 2.0 {
                ((x / a).powi(2) + (y / b).powi(2)).sqrt()
            } else {
                ((x.abs() / a).powf(n) + (y.abs() / b).powf(n)).powf(1.0 / n)
            };
            q * (1.0 - 1.0 / rho)
        };
        // Flat end caps: intersection of the side surface with the slab 0 <= s <= len.
        let e = (-s).max(s - self.len);
        let f = if side > 0.0 && e > 0.0 {
            (side * side + e * e).sqrt()
        } else {
            side.max(e)
        };
        match self.cut_y {
            Some(cy) => {
                let c = cy - p.y;
                if f > 0.0 && c > 0.0 {
                    (f * f + c * c).sqrt()
                } else {
                    f.max(c)
                }
            }
            None => f,
        }
    }

    /// Distance from `p` to the part's bounding box (m, 0 inside it).
    pub fn bbox_distance(&self, p: DVec3) -> f64 {
        let (lo, hi) = self.bbox;
        let d = (lo - p).max(p - hi).max(DVec3::ZERO);
        d.length()
    }
}

/// Polynomial smooth minimum with blend radius `k` (m): equals `min(a, b)` when they differ by
/// more than `k`, and rounds the crease within `k`.
pub fn smin(a: f64, b: f64, k: f64) -> f64 {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// A body: parts joined in order, part `i` blended into the union of the earlier ones with
/// radius `blend[i]` (m). A part of one side (`side[i]` = +1 left, -1 right; 0 the middle)
/// counts only on its side of the mid-plane x = 0, so the legs stay two volumes below the
/// crotch instead of being blended into one (the body is symmetric, so the field stays
/// continuous across the mid-plane).
#[derive(Clone, Debug)]
pub struct BodyShape {
    /// The parts.
    pub parts: Vec<Loft>,
    /// Blend radius of each part with the parts before it (m).
    pub blend: Vec<f64>,
    /// Side of each part: +1 the avatar's left (x > 0), -1 its right, 0 both.
    pub side: Vec<f64>,
}

impl BodyShape {
    /// The field of each part at `p` into `out` (length = part count), culled by bounding box:
    /// a part whose box is farther than `far` (m) reports the box distance (a lower bound).
    /// A part on the other side of the mid-plane reports `f64::INFINITY`.
    pub fn part_fields(&self, p: DVec3, far: f64, out: &mut [f64]) {
        for (i, (o, part)) in out.iter_mut().zip(&self.parts).enumerate() {
            let bd = part.bbox_distance(p);
            *o = if !self.on_its_side(i, p) {
                f64::INFINITY
            } else if bd > far {
                bd
            } else {
                part.field(p)
            };
        }
    }

    /// Whether `p` is on part `i`'s side of the mid-plane (always, for a middle part).
    fn on_its_side(&self, i: usize, p: DVec3) -> bool {
        let s = self.side.get(i).copied().unwrap_or(0.0);
        s == 0.0 || s * p.x >= 0.0
    }

    /// The body's field at `p` (m, negative inside).
    pub fn field(&self, p: DVec3) -> f64 {
        let far = self.blend.iter().cloned().fold(0.0, f64::max) * 2.0 + 0.01;
        let mut f = f64::INFINITY;
        for (i, part) in self.parts.iter().enumerate() {
            if !self.on_its_side(i, p) {
                continue;
            }
            let bd = part.bbox_distance(p);
            let fi = if bd > far { bd } else { part.field(p) };
            f = if i == 0 {
                fi
            } else {
                smin(f, fi, self.blend[i])
            };
        }
        f
    }

    /// Bounding box of all parts (m).
    pub fn bbox(&self) -> (DVec3, DVec3) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in &self.parts {
            lo = lo.min(p.bbox.0);
            hi = hi.max(p.bbox.1);
        }
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_perimeter_matches_ramanujan() {
        let (a, b) = (0.18f64, 0.13f64);
        let h = ((a - b) / (a + b)).powi(2);
        let ram =
            std::f64::consts::PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
        assert!((section_perimeter(a, b, b, 2.0) - ram).abs() < 1e-5);
        let s = girth_station(0.5, 1.0, 0.7, 0.8, 2.3);
        assert!((section_perimeter(s.a, s.bf, s.bb, s.n) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn cylinder_field_is_a_distance() {
        let st = [
            Station::ellipse(0.0, 0.1, 0.1, 0.1),
            Station::ellipse(1.0, 0.1, 0.1, 0.1),
        ];
        let l = Loft::new(DVec3::ZERO, DVec3::Y, DVec3::X, &st);
        assert!((l.field(DVec3::new(0.3, 0.5, 0.0)) - 0.2).abs() < 1e-12);
        assert!((l.field(DVec3::new(0.0, 0.5, -0.05)) + 0.05).abs() < 1e-12);
        assert!((l.field(DVec3::new(0.0, 1.5, 0.0)) - 0.5).abs() < 1e-12);
        // v = u x w = x cross y = +z (front).
        assert!((l.v - DVec3::Z).length() < 1e-12);
    }

    #[test]
    fn pchip_does_not_overshoot() {
        let ts = [0.0, 0.5, 0.6, 1.0];
        let ys = [1.0, 1.0, 2.0, 2.0];
        let m = pchip_slopes(&ts, &ys);
        for i in 0..=100 {
            let y = pchip(&ts, &ys, &m, i as f64 / 100.0);
            assert!((1.0 - 1e-12..=2.0 + 1e-12).contains(&y));
        }
    }

    #[test]
    fn smin_is_min_far_apart_and_below_near() {
        assert_eq!(smin(0.0, 1.0, 0.1), 0.0);
        assert!(smin(0.0, 0.0, 0.1) < 0.0);
    }
}
