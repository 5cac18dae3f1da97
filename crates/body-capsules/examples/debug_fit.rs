//! Debug helper: where are the worst-fitted lower-body vertices of a preset?
use body_capsules::{Avatar, CapsuleSet, FitParams, LowerBody, Preset};
fn main() {
    let p = std::env::args()
        .nth(1)
        .and_then(|n| Preset::from_name(&n))
        .unwrap_or(Preset::Average);
    let a = Avatar::from_preset(p).unwrap();
    let set = CapsuleSet::fit(&a, &FitParams::default()).unwrap();
    let caps = set.rest();
    let lb = LowerBody::new(&a).unwrap();
    let mut d: Vec<(f64, usize, usize)> = lb
        .vertices
        .iter()
        .map(|&v| {
            let p = a.rest_positions[v].as_dvec3();
            let (sd, i) = caps
                .iter()
                .enumerate()
                .map(|(i, c)| (c.signed_distance(p).0, i))
                .min_by(|x, y| x.0.total_cmp(&y.0))
                .unwrap();
            (sd.abs(), v, i)
        })
        .collect();
    d.sort_by(|x, y| y.0.total_cmp(&x.0));
    for (dist, v, i) in d.iter().take(12) {
        let p = a.rest_positions[*v];
        println!(
            "{:.1} mm at {:.3?} nearest {} dom {}",
            dist * 1000.0,
            p,
            set.capsules[*i].name,
            a.skeleton.label(a.mesh.dominant_joint(*v))
        );
    }
    for c in &set.capsules {
        println!(
            "{} a {:.3?} b {:.3?} r {:.3}",
            c.name, c.a_rest, c.b_rest, c.radius
        );
    }
}
