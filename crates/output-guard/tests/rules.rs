//! The output-path rule, atomic writes, staging and stale clean-up, on real files: a FIFO made
//! with mkfifo, a character device made with mknod (as root), symbolic links, a tmpfs mount
//! point (as root), and the umask.

use output_guard::{
    GuardError, PartialFile, Staging, check_file, check_folder, clean_stale, write_file,
};
use std::ffi::OsStr;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh folder for one test.
fn scratch(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("og-rules-{tag}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions.
    unsafe { libc::geteuid() == 0 }
}

/// The refusal's text, which must name the path and what it is.
fn refusal(r: Result<impl std::fmt::Debug, GuardError>, path: &Path, what: &str) -> String {
    let e = r.expect_err("refused");
    let text = e.to_string();
    assert!(matches!(e, GuardError::Refused { .. }), "{text}");
    assert!(text.contains(&path.display().to_string()), "{text}");
    assert!(text.contains(what), "{text}");
    text
}

#[test]
fn a_fifo_is_refused_as_a_file_and_as_a_folder_and_left_as_it_was() {
    let d = scratch("fifo");
    let fifo = d.join("pipe");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    refusal(check_file(&fifo), &fifo, "a FIFO");
    refusal(write_file(&fifo, b"x"), &fifo, "a FIFO");
    refusal(Staging::new(&fifo, &[]), &fifo, "a FIFO");
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert_eq!(listing(&d), ["pipe"], "no partial file left");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_character_device_is_refused() {
    let null = Path::new("/dev/null");
    refusal(check_file(null), null, "a character device");
    if !is_root() {
        println!("skipped the mknod part: not root, mknod is not permitted");
        return;
    }
    let d = scratch("chardev");
    let dev = d.join("mydev");
    let made = Command::new("mknod")
        .arg(&dev)
        .args(["c", "1", "3"])
        .status();
    if !made.is_ok_and(|s| s.success()) {
        println!("skipped the mknod part: mknod failed in this container");
        return;
    }
    refusal(write_file(&dev, b"x"), &dev, "a character device");
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(&dev)
            .unwrap()
            .file_type()
            .is_char_device()
    );
    assert_eq!(listing(&d), ["mydev"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_symbolic_link_as_the_final_component_is_refused_and_links_above_it_are_followed() {
    let d = scratch("link");
    std::fs::write(d.join("real.json"), "old").unwrap();
    std::fs::create_dir(d.join("realdir")).unwrap();
    std::os::unix::fs::symlink("real.json", d.join("link.json")).unwrap();
    std::os::unix::fs::symlink("nowhere", d.join("dangling.json")).unwrap();
    std::os::unix::fs::symlink("realdir", d.join("linkdir")).unwrap();
    for l in ["link.json", "dangling.json"] {
        let p = d.join(l);
        let t = refusal(write_file(&p, b"new"), &p, "a symbolic link");
        assert!(t.contains("give the path it points to"), "{t}");
    }
    refusal(
        Staging::new(d.join("linkdir"), &[]),
        &d.join("linkdir"),
        "a symbolic link",
    );
    assert_eq!(std::fs::read_to_string(d.join("real.json")).unwrap(), "old");
    // A link above the final component is an ordinary folder to write into.
    write_file(d.join("linkdir/inside.json"), b"ok").unwrap();
    assert_eq!(
        std::fs::read_to_string(d.join("realdir/inside.json")).unwrap(),
        "ok"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn folders_and_files_are_not_taken_for_each_other() {
    let d = scratch("kinds");
    std::fs::create_dir(d.join("dir")).unwrap();
    std::fs::write(d.join("file"), "x").unwrap();
    refusal(check_file(d.join("dir")), &d.join("dir"), "a folder");
    refusal(
        check_folder(d.join("file")),
        &d.join("file"),
        "a regular file",
    );
    // A file as an ancestor of the output.
    let under = d.join("file/sub/out.json");
    refusal(check_file(&under), &d.join("file"), "a regular file");
    check_file(d.join("new/deeper/out.json")).unwrap();
    check_folder(d.join("dir")).unwrap();
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_unwritable_folder_is_refused_before_any_work() {
    if is_root() {
        println!("skipped: root may write into any folder");
        return;
    }
    let d = scratch("ro");
    std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o555)).unwrap();
    let e = check_file(d.join("out.json")).unwrap_err().to_string();
    assert!(e.contains("cannot write into the folder"), "{e}");
    std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o755)).unwrap();
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn modes_follow_the_umask_and_a_regular_file_is_replaced_atomically() {
    let d = scratch("mode");
    let target = d.join("out.ssp");
    std::fs::write(&target, "old").unwrap();
    // SAFETY: umask only sets the process's file-creation mask.
    let old = unsafe { libc::umask(0o027) };
    let mut p = PartialFile::create(&target).unwrap();
    // SAFETY: as above.
    unsafe { libc::umask(old) };
    use std::io::Write;
    p.file().write_all(b"new").unwrap();
    assert_eq!(
        std::fs::read_to_string(&target).unwrap(),
        "old",
        "not yet in place"
    );
    let partial = p.path().to_path_buf();
    assert_eq!(
        partial.parent(),
        Some(d.as_path()),
        "in the destination's own folder"
    );
    p.commit().unwrap();
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
    let mode = std::fs::metadata(&target).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640, "0666 & !0027");
    assert_eq!(listing(&d), ["out.ssp"]);
    // A dropped (failed) write leaves the old file and no partial.
    let p = PartialFile::create(&target).unwrap();
    drop(p);
    assert_eq!(listing(&d), ["out.ssp"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_staged_folder_is_all_or_nothing_and_a_commit_removes_stale_owned_files() {
    let base = scratch("stage");
    let target = base.join("out");
    let s = Staging::new(&target, &["summary.json", "*.png"]).unwrap();
    std::fs::write(s.dir().join("summary.json"), "{}").unwrap();
    drop(s);
    assert!(!target.exists(), "a failed command creates no folder");
    assert!(listing(&base).is_empty(), "no staging left");

    std::fs::create_dir_all(&target).unwrap();
    for f in ["old.png", "summary.json", "notes.txt"] {
        std::fs::write(target.join(f), "old").unwrap();
    }
    let s = Staging::new(&target, &["summary.json", "*.png"]).unwrap();
    std::fs::write(s.dir().join("summary.json"), "new").unwrap();
    assert_eq!(
        s.shown(&s.dir().join("summary.json")),
        target.join("summary.json")
    );
    s.commit().unwrap();
    assert_eq!(listing(&target), ["notes.txt", "summary.json"]);
    assert_eq!(
        std::fs::read_to_string(target.join("summary.json")).unwrap(),
        "new"
    );
    assert_eq!(listing(&base), ["out"]);
    std::fs::remove_dir_all(&base).unwrap();
}

/// The id of a process that has exited (and been reaped).
fn dead_pid() -> u32 {
    let mut c = Command::new("true").spawn().unwrap();
    let pid = c.id();
    c.wait().unwrap();
    pid
}

#[test]
fn a_stale_partial_output_of_a_gone_process_is_removed_and_a_live_ones_kept() {
    let d = scratch("stale");
    let dead = dead_pid();
    let stale_dir = d.join(format!(".out.partial-{dead}"));
    std::fs::create_dir(&stale_dir).unwrap();
    std::fs::write(stale_dir.join("trajectory.csv"), "t\n").unwrap();
    let stale_file = d.join(format!(".x.ssp.partial-{dead}-3"));
    std::fs::write(&stale_file, "zip").unwrap();
    let live = d.join(".out.partial-1-0"); // pid 1 runs
    std::fs::create_dir(&live).unwrap();
    let unrelated = d.join(".other.partial-999999999");
    std::fs::create_dir(&unrelated).unwrap();

    Staging::new(d.join("out"), &[]).unwrap().commit().unwrap();
    write_file(d.join("x.ssp"), b"zip").unwrap();
    assert!(!stale_dir.exists() && !stale_file.exists());
    assert!(live.exists(), "a running process's staging is its own");
    assert!(unrelated.exists(), "only the output's own partials");
    assert_eq!(clean_stale(&d, OsStr::new("out")), Vec::<PathBuf>::new());
    std::fs::remove_dir_all(&d).unwrap();
}

/// Runs `cmd`; Err(reason) when it is not permitted here.
fn try_run(cmd: &mut Command) -> Result<(), String> {
    let out = cmd.output().map_err(|e| e.to_string())?;
    if out.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).trim().to_string())
    }
}

#[test]
fn a_tmpfs_mount_point_works_as_an_output_folder_and_as_a_files_folder() {
    let d = scratch("mount");
    let mnt = d.join("volume");
    std::fs::create_dir(&mnt).unwrap();
    if let Err(why) = try_run(
        Command::new("mount")
            .args(["-t", "tmpfs", "tmpfs"])
            .arg(&mnt),
    ) {
        println!("skipped: cannot mount a tmpfs here ({why})");
        std::fs::remove_dir_all(&d).unwrap();
        return;
    }
    let result = std::panic::catch_unwind(|| {
        // The folder itself is the mount point (a container volume given as --out).
        std::fs::write(mnt.join("old.png"), "old").unwrap();
        let s = Staging::new(&mnt, &["*.png"]).unwrap();
        std::fs::write(s.dir().join("summary.json"), "{}").unwrap();
        s.commit().unwrap();
        assert_eq!(listing(&mnt), ["summary.json"]);
        // A file whose folder is the mount point, and a new folder inside it.
        write_file(mnt.join("x.ssp"), b"zip").unwrap();
        let s = Staging::new(mnt.join("run"), &[]).unwrap();
        std::fs::write(s.dir().join("a.csv"), "t").unwrap();
        s.commit().unwrap();
        assert_eq!(listing(&mnt), ["run", "summary.json", "x.ssp"]);
    });
    try_run(Command::new("umount").arg(&mnt)).unwrap();
    std::fs::remove_dir_all(&d).unwrap();
    if let Err(p) = result {
        std::panic::resume_unwind(p);
    }
}
