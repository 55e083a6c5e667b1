//! Atomic writes: a failed write never damages an existing target, and leaves no debris.

use std::path::Path;

use ndarray::Array3;
use vismatch_io::{write_file_atomically, write_picture, IoError, OutputFormat, WriteOptions};

use crate::common::ramp;

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn failed_writes_leave_the_target_intact() {
    let dir = tempfile::tempdir().expect("tempdir");
    let target = dir.path().join("out.png");
    std::fs::write(&target, b"precious").expect("seed");
    let pic = ramp(4, 4);

    // Invalid options: refused before anything is created.
    let opts = WriteOptions { depth: Some(7), ..WriteOptions::default() };
    assert!(write_picture(&target, pic.view(), OutputFormat::Png, &opts).is_err(), "bad depth");
    // An encoder failing mid-way: JPEG cannot be wider than 65535.
    let wide = Array3::<f32>::zeros((1, 70_000, 3));
    let err = write_picture(&target, wide.view(), OutputFormat::Jpeg, &WriteOptions::default())
        .expect_err("too wide");
    assert!(matches!(err, IoError::Unsupported(_)), "{err}");
    // A header line the RADIANCE writer refuses.
    let opts = WriteOptions { header_lines: vec!["a\nb".into()], ..WriteOptions::default() };
    assert!(
        write_picture(&target, pic.view(), OutputFormat::Radiance, &opts).is_err(),
        "bad header line"
    );

    assert_eq!(std::fs::read(&target).expect("still there"), b"precious", "target untouched");
    assert_eq!(entries(dir.path()), ["out.png"], "no temporary files left");
}

#[test]
fn missing_directory_is_an_io_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let target = dir.path().join("no/such/dir/out.hdr");
    let err =
        write_picture(&target, ramp(2, 2).view(), OutputFormat::Radiance, &WriteOptions::default())
            .expect_err("no directory");
    assert!(
        matches!(err, IoError::Io(ref e) if e.kind() == std::io::ErrorKind::NotFound),
        "{err:?}"
    );
    assert!(entries(dir.path()).is_empty(), "nothing created");
}

#[test]
fn target_that_is_a_directory_is_left_alone() {
    let dir = tempfile::tempdir().expect("tempdir");
    let target = dir.path().join("taken.exr");
    std::fs::create_dir(&target).expect("mkdir");
    std::fs::write(target.join("inside"), b"keep").expect("seed");
    let r = write_picture(&target, ramp(2, 2).view(), OutputFormat::Exr, &WriteOptions::default());
    assert!(matches!(r, Err(IoError::Io(_))), "rename over a directory fails: {r:?}");
    assert_eq!(std::fs::read(target.join("inside")).expect("kept"), b"keep", "directory untouched");
    assert_eq!(entries(dir.path()), ["taken.exr"], "temporary file removed");
}

#[test]
fn successful_writes_replace_the_target() {
    let dir = tempfile::tempdir().expect("tempdir");
    for format in [
        OutputFormat::Png,
        OutputFormat::Jpeg,
        OutputFormat::Tiff,
        OutputFormat::Radiance,
        OutputFormat::Exr,
        OutputFormat::Pfm,
    ] {
        let target = dir.path().join(format!("out-{format:?}"));
        std::fs::write(&target, b"old").expect("seed");
        write_picture(&target, ramp(3, 9).view(), format, &WriteOptions::default())
            .expect("writes");
        assert_ne!(std::fs::read(&target).expect("new"), b"old", "{format:?} replaced");
    }
    assert_eq!(entries(dir.path()).len(), 6, "only the targets");
}

#[test]
fn text_files_are_replaced_the_same_way() {
    let dir = tempfile::tempdir().expect("tempdir");
    let target = dir.path().join("map.txt");
    std::fs::write(&target, b"old").expect("seed");
    write_file_atomically(&target, b"1 2\n").expect("writes");
    assert_eq!(std::fs::read(&target).expect("new"), b"1 2\n", "replaced");
    let missing = dir.path().join("no/such/dir/map.txt");
    let err = write_file_atomically(&missing, b"x").expect_err("no directory");
    assert!(matches!(err, IoError::Io(_)), "{err:?}");
    assert_eq!(entries(dir.path()), ["map.txt"], "no temporary files left");
}

/// Writing to a device must not replace it with a regular file: run as root,
/// `vismatch pcond in.hdr /dev/null` would otherwise turn /dev/null into a file
/// and break every later command that reads from it.
#[cfg(unix)]
#[test]
fn r_dev_null_stays_a_device() {
    use std::os::unix::fs::FileTypeExt;
    let null = Path::new("/dev/null");
    if !std::fs::metadata(null).is_ok_and(|m| m.file_type().is_char_device()) {
        eprintln!("note: skipping: /dev/null is not a character device here");
        return;
    }
    let p = ramp(4, 3);
    for fmt in [OutputFormat::Radiance, OutputFormat::Pfm, OutputFormat::Png] {
        write_picture(null, p.view(), fmt, &WriteOptions::default()).expect("write to /dev/null");
        let m = std::fs::metadata(null).expect("/dev/null");
        assert!(m.file_type().is_char_device(), "{fmt:?}: /dev/null is still a device");
    }
}
