//! A uniform grid over points for nearest-neighbour queries (skin vertex look-ups).

use std::collections::HashMap;

use glam::DVec3;

/// Points bucketed in cubic cells.
#[derive(Clone, Debug)]
pub struct PointGrid {
    cell: f64,
    cells: HashMap<(i32, i32, i32), Vec<u32>>,
    points: Vec<DVec3>,
}

impl PointGrid {
    /// Buckets `points` in cells of `cell` metres.
    pub fn new(points: Vec<DVec3>, cell: f64) -> Self {
        let mut cells: HashMap<(i32, i32, i32), Vec<u32>> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            cells.entry(Self::key(*p, cell)).or_default().push(i as u32);
        }
        Self {
            cell,
            cells,
            points,
        }
    }

    fn key(p: DVec3, cell: f64) -> (i32, i32, i32) {
        let k = (p / cell).floor();
        (k.x as i32, k.y as i32, k.z as i32)
    }

    /// Index and distance of the point nearest to `q`, searching up to `max_rings` cells away
    /// (None when nothing is that close).
    pub fn nearest(&self, q: DVec3, max_rings: i32) -> Option<(usize, f64)> {
        let (cx, cy, cz) = Self::key(q, self.cell);
        let mut best: Option<(usize, f64)> = None;
        for ring in 0..=max_rings {
            for dx in -ring..=ring {
                for dy in -ring..=ring {
                    for dz in -ring..=ring {
                        if dx.abs().max(dy.abs()).max(dz.abs()) != ring {
                            continue;
                        }
                        if let Some(list) = self.cells.get(&(cx + dx, cy + dy, cz + dz)) {
                            for &i in list {
                                let d = (self.points[i as usize] - q).length_squared();
                                if best.is_none_or(|b| d < b.1) {
                                    best = Some((i as usize, d));
                                }
                            }
                        }
                    }
                }
            }
            // Anything found within `ring` cells is exact once the next ring cannot be closer.
            if let Some((_, d)) = best {
                if d.sqrt() <= ring as f64 * self.cell {
                    break;
                }
            }
        }
        best.map(|(i, d)| (i, d.sqrt()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_matches_brute_force() {
        let pts: Vec<DVec3> = (0..500)
            .map(|i| {
                let f = i as f64;
                DVec3::new((f * 0.37).sin(), (f * 0.11).cos(), (f * 0.73).sin() * 0.5)
            })
            .collect();
        let g = PointGrid::new(pts.clone(), 0.1);
        for k in 0..50 {
            let q = DVec3::new((k as f64 * 0.9).cos() * 0.8, (k as f64 * 0.3).sin(), 0.1);
            let brute = pts
                .iter()
                .enumerate()
                .map(|(i, p)| (i, (*p - q).length()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            let (i, d) = g.nearest(q, 30).unwrap();
            assert!((d - brute.1).abs() < 1e-12, "{i} vs {}", brute.0);
        }
    }
}
