//! Who may change a running run: the checks of the launcher's request channel
//! (`<run>/requests/`, see `launcher/supervisor.rs`) and of the binaries a swap starts.
//!
//! - The requests directory is the run user's, owner-only (0700): the launcher creates it
//!   so at start and reads no request while it is otherwise.
//! - A request file is a regular file (not a link) owned by the user who started the run.
//! - A swap's `--exe` is a regular file owned by that user or by root, writable by nobody
//!   else (another user could otherwise replace what it runs).
//!
//! A process of the same user can still do anything the user can (write requests, edit the
//! pinned inputs, signal or trace the run's processes, write its shared memory): the bus
//! guards against other users, not against the user. See `bus/README.md`, "Security".

use std::fs::Metadata;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::Path;

/// The effective uid of this process.
#[must_use]
pub fn our_uid() -> u32 {
    // SAFETY: geteuid has no preconditions.
    unsafe { libc::geteuid() }
}

/// Why a file of `kind` (`uid`, `mode`, a regular file or directory as `shape_ok` says)
/// may not be trusted by a process of `ours`, if it may not. `owners`: the uids allowed;
/// `private`: no access for group and others at all (else: no write).
fn refuse(
    what: &str,
    (uid, mode, shape_ok): (u32, u32, bool),
    owners: &[u32],
    private: bool,
) -> Result<(), String> {
    if !shape_ok {
        return Err(format!(
            "{what} is not a regular file or directory of its kind"
        ));
    }
    if !owners.contains(&uid) {
        return Err(format!(
            "{what} is owned by uid {uid}, not by the run's user (uid {})",
            owners[0]
        ));
    }
    let forbidden = if private { 0o077 } else { 0o022 };
    if mode & forbidden != 0 {
        return Err(format!(
            "{what} has mode {:o}: {} may not {}",
            mode & 0o7777,
            "group or others",
            if private { "access it" } else { "write it" }
        ));
    }
    Ok(())
}

fn facts(m: &Metadata, shape_ok: bool) -> (u32, u32, bool) {
    (m.uid(), m.permissions().mode(), shape_ok)
}

/// The requests directory `dir` may be read: the run user's, owner-only.
pub fn check_requests_dir(dir: &Path) -> Result<(), String> {
    let m = std::fs::symlink_metadata(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    refuse(
        &dir.display().to_string(),
        facts(&m, m.is_dir()),
        &[our_uid()],
        true,
    )
}

/// The request file `path` may be read: a regular file of the run's user.
pub fn check_request_file(path: &Path) -> Result<(), String> {
    let m = std::fs::symlink_metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (uid, _, shape) = facts(&m, m.file_type().is_file());
    // Its mode is the writer's umask's: only who wrote it matters.
    refuse(
        &path.display().to_string(),
        (uid, 0, shape),
        &[our_uid()],
        true,
    )
}

/// The binary `exe` a swap asks for may be started: a regular file of the run's user or
/// root that nobody else may write.
pub fn check_exe(exe: &Path) -> Result<(), String> {
    let m = std::fs::metadata(exe).map_err(|e| format!("--exe {}: {e}", exe.display()))?;
    refuse(
        &format!("--exe {}", exe.display()),
        facts(&m, m.is_file()),
        &[our_uid(), 0],
        false,
    )
}

/// Creates the requests directory of a run, owner-only (an existing one is made so).
pub fn create_private_dir(dir: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::DirBuilderExt;
    match std::fs::DirBuilder::new().mode(0o700).create(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        other => other?,
    }
    std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700))
}

/// iceoryx2 0.10 creates its global management segment (`/dev/shm/<prefix>…global_mgmt`,
/// a node counter) readable and writable by everyone and has no setting for it: once a
/// node of the run exists, it is made owner-only here (a process that opened it before
/// keeps its descriptor; see `bus/README.md`, "Security").
pub fn tighten_global_mgmt(prefix: &str) {
    for p in crate::base::isolation::shm_files_with_prefix(prefix) {
        if p.to_string_lossy().ends_with("global_mgmt") {
            let _ = std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o600));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn another_users_request_or_a_shared_dir_or_a_writable_exe_is_refused_naming_why() {
        let me = 1000;
        let other = refuse("r.json", (1001, 0, true), &[me], true).unwrap_err();
        assert!(
            other.contains("owned by uid 1001, not by the run's user (uid 1000)"),
            "{other}"
        );
        assert!(refuse("r.json", (me, 0, true), &[me], true).is_ok());
        let shared = refuse("requests", (me, 0o40750, true), &[me], true).unwrap_err();
        assert!(
            shared.contains("mode 750") && shared.contains("access it"),
            "{shared}"
        );
        let writable = refuse("--exe x", (0, 0o100775, true), &[me, 0], false).unwrap_err();
        assert!(writable.contains("write it"), "{writable}");
        assert!(refuse("--exe x", (0, 0o100755, true), &[me, 0], false).is_ok());
        let link = refuse("r.json", (me, 0, false), &[me], true).unwrap_err();
        assert!(link.contains("not a regular file"), "{link}");
    }

    #[test]
    fn a_private_dir_is_made_owner_only_and_passes_its_check() {
        let d = std::env::temp_dir().join(format!("lstrust{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o755)).unwrap();
        assert!(check_requests_dir(&d).unwrap_err().contains("mode 755"));
        create_private_dir(&d).unwrap();
        assert_eq!(check_requests_dir(&d), Ok(()));
        let f = d.join("x.request.json");
        std::fs::write(&f, "{}").unwrap();
        assert_eq!(check_request_file(&f), Ok(()));
        std::os::unix::fs::symlink(&f, d.join("link.request.json")).unwrap();
        assert!(check_request_file(&d.join("link.request.json")).is_err());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
