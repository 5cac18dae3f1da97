//! Arm motions danced with every step, the turning steps and the dance heading, on skeletons
//! with any rest orientation (a plain and a twisted, Z-up centimetre Mixamo rig).

mod common;

use anim::{ArmMotion, DanceSpec, HulaRig, HumanoidRole, Player, Pose, PoseMotion, Skeleton};
use anim::{StepKind, StepSpec};
use glam::{Mat4, Quat, Vec3};

fn rigs() -> Vec<(&'static str, Skeleton)> {
    vec![
        ("mixamo", common::mixamo(false)),
        ("mixamo-twisted", common::mixamo(true)),
    ]
}

fn rot(m: &Mat4) -> Quat {
    m.to_scale_rotation_translation().1.normalize()
}

fn pos(m: &Mat4) -> Vec3 {
    m.w_axis.truncate()
}

/// Largest rotation of any joint between consecutive 1/60 s samples of one cycle (rad).
fn max_rotation_per_frame(s: &Skeleton, clip: &anim::Clip, period: f32) -> f32 {
    let n = (period * 60.0).ceil() as usize;
    let mut pose = Pose::rest(s);
    let mut prev: Option<Vec<Quat>> = None;
    let mut max = 0.0f32;
    for i in 0..=n {
        pose.reset_to_rest(s);
        clip.sample(period * i as f32 / n as f32, &mut pose.local);
        pose.update_world(s);
        let now: Vec<Quat> = pose.world.iter().map(rot).collect();
        if let Some(p) = &prev {
            for (a, b) in p.iter().zip(&now) {
                max = max.max(a.angle_between(*b));
            }
        }
        prev = Some(now);
    }
    max
}

/// Every step with every arm motion loops (same pose and velocity at 0 and the period) and no
/// joint turns more than 20° between 1/60 s frames at 90 BPM (a jump would; the fastest, a huli
/// half turn with the kāholo arms changing sides, measures 14°).
#[test]
fn every_step_with_every_arm_motion_loops_and_moves_continuously() {
    let mut worst = (0.0f32, String::new());
    for (name, s) in rigs() {
        let rig = HulaRig::from_skeleton(&s).unwrap();
        for kind in StepKind::ALL {
            for arms in ArmMotion::ALL {
                let spec = StepSpec {
                    arms,
                    ..StepSpec::new(kind)
                };
                let clip = rig.bake(&s, &spec).unwrap();
                let period = spec.period_s();
                assert!((clip.end_s - period).abs() < 1e-6);
                let (mut a, mut b) = (PoseMotion::rest(&s), PoseMotion::rest(&s));
                a.sample_clip(&s, &clip, 0.0);
                b.sample_clip(&s, &clip, period);
                for j in 0..s.len() {
                    let (pa, pb) = (pos(&a.world[j]), pos(&b.world[j]));
                    assert!(
                        pa.abs_diff_eq(pb, 1e-4),
                        "{name} {kind:?} {arms:?} joint {j}"
                    );
                    assert!(
                        rot(&a.world[j]).angle_between(rot(&b.world[j])) < 1e-3,
                        "{name} {kind:?} {arms:?} joint {j} rotation"
                    );
                    let (va, vb) = (a.world_dot[j].w_axis, b.world_dot[j].w_axis);
                    assert!(
                        va.abs_diff_eq(vb, 1e-3 * (1.0 + va.length())),
                        "{name} {kind:?} {arms:?} joint {j} velocity {va:?} vs {vb:?}"
                    );
                }
                let m = max_rotation_per_frame(&s, &clip, period);
                if m > worst.0 {
                    worst = (m, format!("{name} {kind:?} {arms:?}"));
                }
                assert!(
                    m < 20f32.to_radians(),
                    "{name} {kind:?} {arms:?}: a joint turns {:.1}° in 1/60 s",
                    m.to_degrees()
                );
            }
        }
    }
    println!(
        "largest joint rotation between 1/60 s frames: {:.1}° ({})",
        worst.0.to_degrees(),
        worst.1
    );
}

/// The arm motions put the hands where their descriptions say, in scene space, on both rigs.
#[test]
fn hands_go_where_the_motions_say() {
    for (name, s) in rigs() {
        let rig = HulaRig::from_skeleton(&s).unwrap();
        let roles = rig.roles();
        let hand = |r| roles.get(r).unwrap();
        let (lh, rh) = (hand(HumanoidRole::LeftHand), hand(HumanoidRole::RightHand));
        let head = roles.get(HumanoidRole::Head).unwrap();
        let mut pose = Pose::rest(&s);
        let at = |arms: ArmMotion, count: f32, pose: &mut Pose| {
            let spec = StepSpec {
                arms,
                ..StepSpec::new(StepKind::Kao)
            };
            rig.pose_at(&s, &spec, count * spec.beat_s(), pose);
        };
        // Lani at count 2: both hands above the head.
        at(ArmMotion::Lani, 2.0, &mut pose);
        let top = pos(&pose.world[head]).y;
        for h in [lh, rh] {
            assert!(pos(&pose.world[h]).y > top, "{name} lani");
        }
        // Hands on hips: both hands at hip height, beside the pelvis, within 25 cm of it.
        at(ArmMotion::Hips, 0.5, &mut pose);
        let pelvis = pos(&pose.world[rig.pelvis_joint()]);
        for h in [lh, rh] {
            let p = pos(&pose.world[h]);
            assert!(
                (p - pelvis).length() < 0.25,
                "{name} hips: {p:?} vs {pelvis:?}"
            );
        }
        // Kāholo arms at count 1.5: the right hand out to the right at shoulder height, the
        // left hand in front of the chest.
        at(ArmMotion::Kaholo, 1.5, &mut pose);
        let (l, r) = (pos(&pose.world[lh]), pos(&pose.world[rh]));
        assert!(
            r.x < -0.55 && (r.y - 1.35).abs() < 0.12,
            "{name} kāholo right {r:?}"
        );
        assert!(l.x.abs() < 0.15 && l.z > 0.15, "{name} kāholo left {l:?}");
        // Aloha at count 0: both hands over the heart (within 10 cm of the mid-line at chest
        // height); at count 3: forward.
        at(ArmMotion::Aloha, 0.0, &mut pose);
        for h in [lh, rh] {
            let p = pos(&pose.world[h]);
            assert!(
                p.x.abs() < 0.1 && (1.05..1.45).contains(&p.y),
                "{name} aloha heart {p:?}"
            );
        }
        at(ArmMotion::Aloha, 3.0, &mut pose);
        assert!(pos(&pose.world[lh]).z > 0.45, "{name} aloha out");
    }
}

/// Heading of the pelvis about the vertical, from its world rotation relative to rest (rad).
fn pelvis_heading(rest: Quat, now: Quat) -> f32 {
    let f = (now * rest.inverse()) * Vec3::Z;
    f.x.atan2(f.z)
}

/// Kaʻapuni turns a full circle to the left, huli to the right; the heading moves
/// continuously and the clip ends facing where it started, 360° on.
#[test]
fn turns_go_full_circle() {
    for (name, s) in rigs() {
        let rig = HulaRig::from_skeleton(&s).unwrap();
        let pj = rig.pelvis_joint();
        let rest = rot(&s.rest_world()[pj]);
        for (kind, total) in [(StepKind::Kaapuni, 360.0f32), (StepKind::Huli, -360.0)] {
            let spec = StepSpec::new(kind);
            let clip = rig.bake(&s, &spec).unwrap();
            let mut pose = Pose::rest(&s);
            let n = 480;
            let mut turned = 0.0f32;
            let mut prev: Option<f32> = None;
            let mut max_step = 0.0f32;
            for i in 0..=n {
                pose.reset_to_rest(&s);
                clip.sample(spec.period_s() * i as f32 / n as f32, &mut pose.local);
                pose.update_world(&s);
                let h = pelvis_heading(rest, rot(&pose.world[pj]));
                if let Some(p) = prev {
                    let d = (h - p + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
                        - std::f32::consts::PI;
                    max_step = max_step.max(d.abs());
                    turned += d;
                }
                prev = Some(h);
            }
            println!(
                "{name} {kind:?}: turned {:.2}°, largest step {:.2}°",
                turned.to_degrees(),
                max_step.to_degrees()
            );
            assert!(
                (turned.to_degrees() - total).abs() < 3.0,
                "{name} {kind:?}: {turned}"
            );
            assert!(max_step.to_degrees() < 6.0, "{name} {kind:?}");
        }
    }
}

/// A dance heading turns the whole body about the stance centre: every joint of the dance at
/// heading 90° is the heading-0 joint turned 90° about the vertical through the feet's centre,
/// also in kaʻapuni, whose own turn pivots on the left foot.
#[test]
fn a_dance_heading_turns_the_whole_dancer() {
    for (name, s) in rigs() {
        let roles = HulaRig::from_skeleton(&s).unwrap().roles().clone();
        let rest = s.rest_world();
        let feet = [HumanoidRole::LeftFoot, HumanoidRole::RightFoot]
            .map(|r| pos(&rest[roles.get(r).unwrap()]));
        let centre = 0.5 * (feet[0] + feet[1]);
        let turn = Quat::from_rotation_y(90f32.to_radians());
        let mut steps = DanceSpec::default_dance();
        steps.steps[0].arms = ArmMotion::Kaholo;
        steps.steps[1] = StepSpec {
            arms: ArmMotion::Kai,
            ..StepSpec::new(StepKind::Kaapuni)
        };
        let turned = DanceSpec {
            heading_deg: 90.0,
            ..steps.clone()
        };
        let (mut a, mut b) = (
            Player::from_dance(&s, &steps).unwrap(),
            Player::from_dance(&s, &turned).unwrap(),
        );
        let (mut ma, mut mb) = (PoseMotion::rest(&s), PoseMotion::rest(&s));
        for t in [
            0.0f32, 0.25, 1.3, 1.7, 4.0, 4.4, 5.6, 6.667, 7.3, 7.9, 9.0, 10.5,
        ] {
            a.seek(t);
            b.seek(t);
            a.sample(&s, &mut ma);
            b.sample(&s, &mut mb);
            for j in 0..s.len() {
                let want = centre + turn * (pos(&ma.world[j]) - centre);
                let got = pos(&mb.world[j]);
                assert!(
                    got.abs_diff_eq(want, 2e-3),
                    "{name} t {t} joint {j}: {got:?} vs {want:?}"
                );
                let wr = turn * rot(&ma.world[j]);
                assert!(
                    wr.angle_between(rot(&mb.world[j])) < 0.01,
                    "{name} t {t} joint {j}"
                );
            }
        }
    }
}

/// Older project files have neither the arms nor the heading: they load as before.
#[test]
fn older_specs_load_with_the_ready_arms_and_no_heading() {
    let old = r#"{"steps":[{"kind":"kaholo","tempo_bpm":90.0,"amplitude":0.05,"counts":8}],"crossfade_s":0.3}"#;
    let d: DanceSpec = serde_json::from_str(old).unwrap();
    assert_eq!(d.steps[0].arms, ArmMotion::Ready);
    assert_eq!(d.steps[0].ending, anim::StepEnding::None);
    assert_eq!(d.heading_deg, 0.0);
    let kinds = r#"["ami_kahela","kaapuni","huli"]"#;
    let k: Vec<StepKind> = serde_json::from_str(kinds).unwrap();
    assert_eq!(k, [StepKind::AmiKahela, StepKind::Kaapuni, StepKind::Huli]);
}

/// A huli at the end of a step: the dancer turns half round to the right over the step's last
/// 2 counts and dances the next step facing the back; one huli in a pass makes the dance loop
/// over two passes (the second facing the back first), so the heading accumulates across the
/// passes and the loop closes without a jump; two huli in a pass close it in one.
#[test]
fn a_huli_ending_turns_the_next_steps_and_loops_without_a_jump() {
    use anim::StepEnding;
    use std::f32::consts::{PI, TAU};
    for (name, s) in rigs() {
        let rig = HulaRig::from_skeleton(&s).unwrap();
        let pj = rig.pelvis_joint();
        let rest = rot(&s.rest_world()[pj]);
        let dance = DanceSpec {
            steps: vec![
                StepSpec {
                    arms: ArmMotion::Kaholo,
                    ending: StepEnding::Huli,
                    ..StepSpec::new(StepKind::Kaholo)
                },
                StepSpec {
                    counts: 4,
                    ..StepSpec::new(StepKind::Kao)
                },
            ],
            crossfade_s: 0.3,
            heading_deg: 0.0,
        };
        let mut p = Player::from_dance(&s, &dance).unwrap();
        let pass = dance.duration_s();
        let d = p.duration_s().unwrap();
        assert!((d - 2.0 * pass).abs() < 1e-5, "{name}: two passes, {d} s");
        let mut m = PoseMotion::rest(&s);
        let beat = 60.0 / 90.0;
        let heading_at = |p: &mut Player, m: &mut PoseMotion, t: f32| {
            p.seek(t);
            p.sample(&s, m);
            pelvis_heading(rest, rot(&m.world[pj]))
        };
        // Facing the back in the first pass's kaʻo, the front again in the second's.
        let back = heading_at(&mut p, &mut m, 10.0 * beat);
        let front = heading_at(&mut p, &mut m, pass + 10.0 * beat);
        println!(
            "{name}: heading in pass 1's kaʻo {:.1}°, pass 2's {:.1}°",
            back.to_degrees(),
            front.to_degrees()
        );
        assert!((back.abs() - PI).abs() < 0.1, "{name}: {back}");
        assert!(front.abs() < 0.1, "{name}: {front}");
        // Round the whole loop and over its end at 60 Hz: the heading moves continuously
        // (two half turns to the right), every joint moves continuously.
        let n = (d * 60.0).ceil() as usize + 30;
        let (mut turned, mut max_turn, mut max_move) = (0.0f32, 0.0f32, 0.0f32);
        let mut worst = (0, 0.0);
        let mut prev: Option<(f32, Vec<Vec3>)> = None;
        for i in 0..=n {
            let h = heading_at(&mut p, &mut m, i as f32 / 60.0);
            let at: Vec<Vec3> = m.world.iter().map(pos).collect();
            if let Some((ph, pa)) = &prev {
                let dh = (h - ph + PI).rem_euclid(TAU) - PI;
                if i as f32 / 60.0 <= d {
                    turned += dh;
                }
                max_turn = max_turn.max(dh.abs());
                for (j, (a, b)) in pa.iter().zip(&at).enumerate() {
                    if (*a - *b).length() > max_move {
                        max_move = (*a - *b).length();
                        worst = (j, i as f32 / 60.0);
                    }
                }
            }
            prev = Some((h, at));
        }
        println!(
            "{name}: turned {:.1}° a loop, largest step {:.2}° and {:.1} mm a frame ({} at {:.2} s)",
            turned.to_degrees(),
            max_turn.to_degrees(),
            max_move * 1e3,
            s.joints[worst.0].name,
            worst.1
        );
        assert!(
            (turned.to_degrees() + 360.0).abs() < 5.0,
            "{name}: {turned}"
        );
        assert!(max_turn.to_degrees() < 8.0, "{name}: {max_turn}");
        // (the extended hands of kāholo go round at up to 4.1 m/s in the turn)
        assert!(max_move < 0.1, "{name}: a joint jumps {max_move} m");
        // Two huli in a pass: back to the front at its end, one pass.
        let mut twice = dance.clone();
        twice.steps[1].ending = StepEnding::HuliLeft;
        let p2 = Player::from_dance(&s, &twice).unwrap();
        assert!((p2.duration_s().unwrap() - pass).abs() < 1e-5);
    }
    // The turn needs its 2 counts.
    let short = StepSpec {
        counts: 1,
        ending: StepEnding::Huli,
        ..StepSpec::new(StepKind::Kao)
    };
    let e = short.validate().unwrap_err().to_string();
    assert!(e.contains("2 counts"), "{e}");
}

/// The fastest the wrist and the fingertips (18 cm past the wrist along the hand, carried by
/// the hand joint) move over `length` s of the motion `pose_at` gives on `s`, sampled at
/// 240 Hz (m/s).
fn hand_speeds(s: &Skeleton, length: f32, mut pose_at: impl FnMut(f32, &mut Pose)) -> (f32, f32) {
    let roles = anim::RoleMap::detect(s);
    let rest = s.rest_world();
    let tips: Vec<(usize, Vec3)> = [
        (HumanoidRole::LeftLowerArm, HumanoidRole::LeftHand),
        (HumanoidRole::RightLowerArm, HumanoidRole::RightHand),
    ]
    .iter()
    .map(|&(f, h)| {
        let (f, h) = (roles.get(f).unwrap(), roles.get(h).unwrap());
        let along = (pos(&rest[h]) - pos(&rest[f])).normalize() * 0.18;
        (h, rest[h].inverse().transform_point3(pos(&rest[h]) + along))
    })
    .collect();
    let dt = 1.0 / 240.0;
    let n = (length / dt).ceil() as usize;
    let mut pose = Pose::rest(s);
    let mut prev: Option<Vec<Vec3>> = None;
    let (mut wrist, mut tip) = (0.0f32, 0.0f32);
    for i in 0..=n {
        pose_at(i as f32 * dt, &mut pose);
        let now: Vec<Vec3> = tips
            .iter()
            .flat_map(|&(h, t)| [pos(&pose.world[h]), pose.world[h].transform_point3(t)])
            .collect();
        if let Some(p) = &prev {
            for (k, (a, b)) in p.iter().zip(&now).enumerate() {
                let v = (*b - *a).length() / dt;
                if k % 2 == 0 {
                    wrist = wrist.max(v);
                } else {
                    tip = tip.max(v);
                }
            }
        }
        prev = Some(now);
    }
    (wrist, tip)
}

/// A dancer's hands move at about 2–4 m/s at most: every arm motion at 120 BPM, danced with
/// kaʻo (the hips swaying, the feet still), keeps the wrists and the fingertips under 4 m/s.
#[test]
fn hands_move_no_faster_than_a_dancers() {
    let mut too_fast = Vec::new();
    for (name, s) in rigs() {
        for arms in ArmMotion::ALL {
            let spec = StepSpec {
                arms,
                tempo_bpm: 120.0,
                ..StepSpec::new(StepKind::Kao)
            };
            let rig = HulaRig::from_skeleton(&s).unwrap();
            let (wrist, tip) =
                hand_speeds(&s, spec.period_s(), |t, p| rig.pose_at(&s, &spec, t, p));
            println!("{name} {arms:?} at 120 BPM: wrist {wrist:.2} m/s, fingertips {tip:.2} m/s");
            if tip >= 4.0 || wrist >= 4.0 {
                too_fast.push(format!("{name} {arms:?}: {wrist:.2} / {tip:.2} m/s"));
            }
        }
    }
    assert!(too_fast.is_empty(), "{too_fast:?}");
}

/// The change from one arm motion to the next takes two counts (`anim::ARM_CHANGE_COUNTS`), so
/// the hands keep a dancer's speed there too: a dance of 4 counts of kaʻo with each arm motion
/// in turn at 120 BPM, looping, keeps wrists and fingertips under 4 m/s over the whole loop.
#[test]
fn changing_arm_motions_keeps_the_hands_at_a_dancers_speed() {
    for (name, s) in rigs() {
        let dance = DanceSpec {
            steps: ArmMotion::ALL
                .iter()
                .map(|&arms| StepSpec {
                    arms,
                    tempo_bpm: 120.0,
                    counts: 4,
                    ..StepSpec::new(StepKind::Kao)
                })
                .collect(),
            crossfade_s: 0.3,
            heading_deg: 0.0,
        };
        let mut p = Player::from_dance(&s, &dance).unwrap();
        let mut m = PoseMotion::rest(&s);
        let length = p.duration_s().unwrap() + 0.5;
        let (wrist, tip) = hand_speeds(&s, length, |t, pose| {
            p.seek(t);
            p.sample(&s, &mut m);
            m.write_pose(pose);
        });
        println!(
            "{name}: every arm motion in turn at 120 BPM: wrist {wrist:.2} m/s, fingertips {tip:.2} m/s"
        );
        assert!(wrist < 4.0 && tip < 4.0, "{name}: {wrist} / {tip} m/s");
    }
}
