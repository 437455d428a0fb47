//! The recorder's journal (`record/run.mcap.journal`): what a SIGKILL must not lose of the
//! MCAP file being written. The file holds every complete chunk (flushed to the OS when the
//! chunk is written); the journal, a file mapped shared, holds the open chunk's message
//! records as they are committed and the length of the file they follow. A process killed at
//! any instruction leaves both in the page cache: a replacement truncates the file to the
//! journal's length, replays the open chunk and continues, writing the same bytes.
//!
//! Layout: `[magic u64][active u64][slot 0: file u64, chunk u64][slot 1: ...]`, the chunk's
//! records from byte `DATA`. A message is copied in, then the active slot's chunk length
//! grows (one word). When a chunk is written and flushed, the other slot gets the new file
//! length and chunk length 0, then `active` flips (one word): every instant holds a whole
//! state.

use std::fs::OpenOptions;
use std::io;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

const MAGIC: u64 = u64::from_le_bytes(*b"lsjrnl01");
/// Offset of the open chunk's records.
const DATA: usize = 64;

/// A journal file, mapped.
pub struct Journal {
    base: *mut u8,
    size: usize,
}

// SAFETY: the mapping is owned by this value; one process writes it.
unsafe impl Send for Journal {}

impl Journal {
    fn map(path: &Path, capacity: usize, create: bool) -> io::Result<Self> {
        use std::os::unix::fs::OpenOptionsExt;
        use std::os::unix::io::AsRawFd;
        let size = DATA + capacity;
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(create)
            .mode(0o600)
            .open(path)?;
        if create {
            file.set_len(size as u64)?;
        } else if file.metadata()?.len() != size as u64 {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "{} is {} bytes, expected {size}",
                    path.display(),
                    file.metadata()?.len()
                ),
            ));
        }
        // SAFETY: a shared read-write mapping of the whole file; the result is checked.
        let p = unsafe {
            libc::mmap(
                core::ptr::null_mut(),
                size,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_SHARED,
                file.as_raw_fd(),
                0,
            )
        };
        if p == libc::MAP_FAILED {
            return Err(io::Error::last_os_error());
        }
        let j = Self {
            base: p.cast(),
            size,
        };
        if create {
            j.word(0).store(MAGIC, Ordering::Relaxed);
        } else if j.word(0).load(Ordering::Relaxed) != MAGIC {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{} is not a record journal", path.display()),
            ));
        }
        Ok(j)
    }

    /// Creates the journal `path` (it must not exist) for chunks of up to `capacity` bytes.
    pub fn create(path: &Path, capacity: usize) -> io::Result<Self> {
        Self::map(path, capacity, true)
    }

    /// Opens the journal a killed recorder left.
    pub fn open(path: &Path, capacity: usize) -> io::Result<Self> {
        Self::map(path, capacity, false)
    }

    fn word(&self, i: usize) -> &AtomicU64 {
        // SAFETY: the header words are 8-aligned (page-aligned mapping) inside it.
        unsafe { &*self.base.add(8 * i).cast::<AtomicU64>() }
    }

    fn active(&self) -> usize {
        (self.word(1).load(Ordering::Acquire) & 1) as usize
    }

    /// The file length the open chunk follows, and the open chunk's records.
    #[must_use]
    pub fn state(&self) -> (u64, &[u8]) {
        let a = self.active();
        let file = self.word(2 + 2 * a).load(Ordering::Acquire);
        let len = (self.word(3 + 2 * a).load(Ordering::Acquire) as usize).min(self.size - DATA);
        // SAFETY: `len` bytes from DATA lie inside the mapping.
        let chunk = unsafe { core::slice::from_raw_parts(self.base.add(DATA), len) };
        (file, chunk)
    }

    /// Copies `bytes` (records committed to the open chunk) to offset `at` of the chunk and
    /// marks the chunk `at + bytes.len()` long.
    pub fn append(&self, at: usize, bytes: &[u8]) {
        let end = at + bytes.len();
        assert!(end <= self.size - DATA, "a journal holds one chunk");
        // SAFETY: [DATA + at, DATA + end) lies inside the mapping; one writer.
        unsafe {
            core::ptr::copy_nonoverlapping(bytes.as_ptr(), self.base.add(DATA + at), bytes.len());
        }
        let a = self.active();
        self.word(3 + 2 * a).store(end as u64, Ordering::Release);
    }

    /// The file is `file_len` bytes long and flushed, the open chunk empty.
    pub fn rollover(&self, file_len: u64) {
        let next = 1 - self.active();
        self.word(2 + 2 * next).store(file_len, Ordering::Relaxed);
        self.word(3 + 2 * next).store(0, Ordering::Relaxed);
        self.word(1).store(next as u64, Ordering::Release);
    }
}

impl Drop for Journal {
    fn drop(&mut self) {
        // SAFETY: unmapping our own mapping.
        unsafe { libc::munmap(self.base.cast(), self.size) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reopened_journal_holds_the_last_whole_state() {
        let dir = std::env::temp_dir().join(format!("lsjournal{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("j");
        let j = Journal::create(&path, 32).unwrap();
        assert_eq!(j.state(), (0, &[][..]));
        j.rollover(100);
        j.append(0, b"abc");
        j.append(3, b"de");
        assert!(
            Journal::create(&path, 32).is_err(),
            "never over an existing one"
        );
        let k = Journal::open(&path, 32).unwrap();
        assert_eq!(k.state(), (100, &b"abcde"[..]));
        j.rollover(200);
        assert_eq!(k.state(), (200, &[][..]));
        assert!(
            Journal::open(&path, 16).is_err(),
            "another capacity is refused"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
