//! Playback: play, pause, seek, speed, loop, cross-fades and step sequences.

mod common;

use anim::DanceSpec;
use anim::HulaRig;
use anim::Player;
use anim::{Channel, ChannelValues, Clip, Interpolation, PoseMotion, Skeleton};
use glam::Vec3;

fn close_all(a: &PoseMotion, b: &PoseMotion, tol: f32) -> bool {
    a.world
        .iter()
        .zip(&b.world)
        .all(|(x, y)| x.abs_diff_eq(*y, tol))
}

fn at(s: &Skeleton, clip: &Clip, t: f32) -> PoseMotion {
    let mut m = PoseMotion::rest(s);
    m.sample_clip(s, clip, t);
    m
}

fn slide(x0: f32, x1: f32, d: f32) -> Clip {
    Clip::new(
        Some("slide".into()),
        vec![Channel {
            target: 0,
            interpolation: Interpolation::Linear,
            times: vec![0.0, d],
            values: ChannelValues::Translation(vec![
                Vec3::new(x0, 0.95, 0.0),
                Vec3::new(x1, 0.95, 0.0),
            ]),
        }],
    )
}

#[test]
fn play_pause_seek_speed_loop() {
    let s = common::mixamo(false);
    let mut p = Player::new();
    let c = p.add_clip(slide(0.0, 1.0, 2.0));
    assert!(p.play(7).is_err());
    p.play(c).unwrap();
    let mut m = PoseMotion::rest(&s);
    p.advance(0.5);
    p.sample(&s, &mut m);
    assert!((m.world[0].w_axis.x - 0.25).abs() < 1e-6);
    assert!((m.joint_velocity(0).x - 0.5).abs() < 1e-5);
    p.pause();
    p.advance(1.0);
    p.sample(&s, &mut m);
    assert!(
        (p.time_s() - 0.5).abs() < 1e-6 && m.joint_velocity(0).length() < 1e-9,
        "paused: no time, no velocity"
    );
    p.resume();
    p.set_speed(2.0);
    p.advance(0.25);
    p.sample(&s, &mut m);
    assert!((p.time_s() - 1.0).abs() < 1e-6);
    assert!(
        (m.joint_velocity(0).x - 1.0).abs() < 1e-5,
        "velocity scales with speed"
    );
    p.seek(1.5);
    p.sample(&s, &mut m);
    assert!(close_all(&m, &at(&s, &p.clips()[c], 1.5), 1e-6));
    // Looping wraps the clip; without looping it holds the last frame.
    p.set_speed(1.0);
    p.seek(2.5);
    p.sample(&s, &mut m);
    assert!((m.world[0].w_axis.x - 0.25).abs() < 1e-5);
    p.set_looping(false);
    p.seek(2.5);
    p.sample(&s, &mut m);
    assert!((m.world[0].w_axis.x - 1.0).abs() < 1e-5);
}

#[test]
fn cross_fade_blends_over_the_set_time_with_consistent_velocity() {
    let s = common::mixamo(false);
    let mut p = Player::new();
    let a = p.add_clip(slide(0.0, 0.0, 1.0));
    let b = p.add_clip(slide(1.0, 2.0, 1.0));
    p.play(a).unwrap();
    p.advance(0.3);
    p.cross_fade_to(b, 0.4).unwrap();
    let mut m = PoseMotion::rest(&s);
    let mut xs = Vec::new();
    for _ in 0..60 {
        p.sample(&s, &mut m);
        xs.push((p.time_s(), m.world[0].w_axis.x, m.joint_velocity(0).x));
        p.advance(0.01);
    }
    // Starts on clip a, ends on clip b (at its own time), monotone in between.
    assert!(xs[0].1.abs() < 1e-6);
    let (t_end, x_end, _) = xs
        .iter()
        .copied()
        .find(|&(t, _, _)| t >= 0.7 + 1e-4)
        .unwrap();
    assert!(
        (x_end - (1.0 + (t_end - 0.3))).abs() < 1e-4,
        "{x_end} at {t_end}"
    );
    assert!(xs.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-6));
    // Velocity agrees with the position's finite difference during the fade.
    for w in xs.windows(3).filter(|w| w[1].0 > 0.32 && w[1].0 < 0.68) {
        let fd = (w[2].1 - w[0].1) / (w[2].0 - w[0].0);
        assert!(
            (fd - w[1].2).abs() < 0.05 * (1.0 + fd.abs()),
            "t {}: fd {fd} vs {}",
            w[1].0,
            w[1].2
        );
    }
}

#[test]
fn a_dance_is_a_sequence_of_steps() {
    let s = common::mixamo(true);
    let dance = DanceSpec::default_dance(); // 8 counts kāholo, 8 counts 'uwehe, 0.3 s fades
    let mut p = Player::from_dance(&s, &dance).unwrap();
    let total = dance.duration_s();
    assert_eq!(p.duration_s(), Some(total));
    let rig = HulaRig::from_skeleton(&s).unwrap();
    let kaholo = rig.bake(&s, &dance.steps[0]).unwrap();
    let uwehe = rig.bake(&s, &dance.steps[1]).unwrap();
    let d0 = dance.steps[0].duration_s();
    let mut m = PoseMotion::rest(&s);
    // Inside the first step, after the wrap-around fade: pure kāholo.
    p.seek(1.0);
    p.sample(&s, &mut m);
    assert!(close_all(&m, &at(&s, &kaholo, 1.0), 1e-5));
    // Inside the second step after its fade: pure 'uwehe at its own time.
    p.seek(d0 + 1.2);
    p.sample(&s, &mut m);
    assert!(close_all(&m, &at(&s, &uwehe, 1.2), 1e-5));
    // During the fade: between the two, no jump at the boundary.
    p.seek(d0 - 1e-4);
    p.sample(&s, &mut m);
    let before = m.world.clone();
    p.seek(d0 + 1e-4);
    p.sample(&s, &mut m);
    for (x, y) in before.iter().zip(&m.world) {
        assert!((x.w_axis - y.w_axis).truncate().length() < 2e-3);
    }
    // Looping back to the start with a fade: no jump at the wrap either.
    p.seek(total - 1e-4);
    p.sample(&s, &mut m);
    let before = m.world.clone();
    p.seek(total + 1e-4);
    assert!(p.time_s() < 1e-3);
    p.sample(&s, &mut m);
    for (x, y) in before.iter().zip(&m.world) {
        assert!((x.w_axis - y.w_axis).truncate().length() < 2e-3);
    }
    // Specs serialise (the project stores these, not keys).
    let json = serde_json::to_string(&dance).unwrap();
    let back: DanceSpec = serde_json::from_str(&json).unwrap();
    assert_eq!(back, dance);
}
