//! Named POSIX shared memory of a run (`/dev/shm/<prefix>...`): the segment of step words and
//! the per-topic mailboxes map their objects through [`map_named_shm`].

/// A shared-memory object could not be opened, sized or mapped.
#[derive(Debug, thiserror::Error)]
pub enum ShmError {
    /// The name holds a NUL byte.
    #[error("shared-memory name {0:?} holds a NUL byte")]
    BadName(String),
    /// `shm_open` failed.
    #[error("shm_open {name:?}: {source}")]
    Open {
        /// Object name.
        name: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// `ftruncate` failed.
    #[error("ftruncate {name:?}: {source}")]
    Truncate {
        /// Object name.
        name: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The object was made by a process speaking another layout version.
    #[error("{name:?} has layout version {found}; this build of the bus speaks version {ours} (is a library or binary of another build in the run?)")]
    Layout {
        /// Object name.
        name: String,
        /// Version found.
        found: u32,
        /// This build's version.
        ours: u32,
    },
    /// `mmap` failed.
    #[error("mmap {name:?}: {source}")]
    Map {
        /// Object name.
        name: String,
        /// The OS error.
        source: std::io::Error,
    },
}

/// Opens (or creates, zero-filled) the POSIX shared-memory object `name` (`/<prefix>...`),
/// grows it to `size` bytes (idempotent: every opener does it) and maps it shared,
/// read-write, owner-only. The step segment and the per-topic mailboxes both use it.
pub fn map_named_shm(name: &str, size: usize) -> Result<*mut u8, ShmError> {
    let cname = std::ffi::CString::new(name).map_err(|_| ShmError::BadName(name.to_string()))?;
    let os = |f: fn(String, std::io::Error) -> ShmError| {
        f(name.to_string(), std::io::Error::last_os_error())
    };
    // SAFETY: plain POSIX shared memory calls on a name of this run; results are checked.
    unsafe {
        let fd = libc::shm_open(cname.as_ptr(), libc::O_CREAT | libc::O_RDWR, 0o600);
        if fd < 0 {
            return Err(os(|name, source| ShmError::Open { name, source }));
        }
        if libc::ftruncate(fd, size as libc::off_t) != 0 {
            let e = os(|name, source| ShmError::Truncate { name, source });
            libc::close(fd);
            return Err(e);
        }
        let p = libc::mmap(
            core::ptr::null_mut(),
            size,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_SHARED,
            fd,
            0,
        );
        libc::close(fd);
        if p == libc::MAP_FAILED {
            return Err(os(|name, source| ShmError::Map { name, source }));
        }
        Ok(p.cast())
    }
}
