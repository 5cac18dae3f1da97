//! What `Avatar::load` refuses before reading: FIFOs, devices, files over the size limit and
//! GLBs whose declared length is not the file's.

use body_capsules::{Avatar, AvatarError, MAX_AVATAR_BYTES};
use std::fs;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("avatar-limits-{name}"));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn reason(e: AvatarError) -> String {
    match e {
        AvatarError::Load { reason, .. } => reason,
        other => panic!("expected a load error, got {other}"),
    }
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_refused_without_reading() {
    assert_eq!(
        reason(Avatar::load("/dev/zero").unwrap_err()),
        "not a regular file"
    );
    let fifo = scratch("fifo").join("dancer.glb");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped the FIFO: mkfifo is not available");
        return;
    }
    assert_eq!(
        reason(Avatar::load(&fifo).unwrap_err()),
        "not a regular file"
    );
}

#[test]
fn a_file_over_the_limit_is_refused_before_reading() {
    let path = scratch("large").join("huge.glb");
    fs::File::create(&path)
        .unwrap()
        .set_len(MAX_AVATAR_BYTES + 1)
        .unwrap();
    let r = reason(Avatar::load(&path).unwrap_err());
    assert!(r.contains("more than an avatar file can be"), "{r}");
}

#[test]
fn a_glb_declaring_another_length_is_refused_and_the_real_one_loads() {
    let dir = scratch("declared");
    let good = dir.join("good.glb");
    fs::write(&good, include_bytes!("../../../assets/avatars/slim.glb")).unwrap();
    assert!(Avatar::load(&good).is_ok());
    let mut bytes = fs::read(&good).unwrap();
    bytes[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    let bad = dir.join("bad.glb");
    fs::write(&bad, &bytes).unwrap();
    let r = reason(Avatar::load(&bad).unwrap_err());
    assert!(r.contains("GLB header declares 4294967295 bytes"), "{r}");
}
