//! The input log of a role whose participant cannot hand its state over in its output (an
//! FMU role): every step's inputs, kept for the run in `/dev/shm/<prefix>inputs_<topic>` (removed
//! with the run's other files), so that a process taking the role over can re-simulate from
//! t0 exactly. Record k lies at `k * (8 + inputs)`: `[k + 1][input 0][input 1]...`, written
//! with one `pwrite` before the step's output is published (whichever process serves the
//! role writes it); a record whose first word is not k + 1 is absent.

use crate::platform::shm::{open_named_shm, ShmError};
use std::os::unix::fs::FileExt;

/// The input log of one role.
pub struct InputLog {
    file: std::fs::File,
    sizes: Vec<usize>,
    buf: Vec<u8>,
    name: String,
}

impl InputLog {
    /// Opens (or creates) the log of the role writing `topic` in the run with iceoryx2
    /// `prefix`, whose inputs are `sizes` bytes each.
    pub fn open(prefix: &str, topic: &str, sizes: &[usize]) -> Result<Self, ShmError> {
        let name = format!("/{prefix}inputs_{}", topic.replace('/', "_"));
        let fd = open_named_shm(&name)?;
        let record = 8 + sizes.iter().sum::<usize>();
        Ok(Self {
            file: std::fs::File::from(fd),
            sizes: sizes.to_vec(),
            buf: vec![0; record],
            name,
        })
    }

    fn record(&self) -> u64 {
        self.buf.len() as u64
    }

    /// Writes the inputs of step `k` (allocation-free).
    pub fn write(&mut self, k: u64, inputs: &[Vec<u8>]) -> std::io::Result<()> {
        self.buf[..8].copy_from_slice(&(k + 1).to_ne_bytes());
        let mut at = 8;
        for (i, n) in inputs.iter().zip(&self.sizes) {
            self.buf[at..at + n].copy_from_slice(&i[..*n]);
            at += n;
        }
        self.file.write_all_at(&self.buf, k * self.record())
    }

    /// Reads the inputs of step `k` into `inputs` (one buffer per input); false if the log
    /// holds none.
    pub fn read(&mut self, k: u64, inputs: &mut [Vec<u8>]) -> std::io::Result<bool> {
        let record = self.record();
        match self.file.read_exact_at(&mut self.buf, k * record) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(false),
            Err(e) => return Err(e),
        }
        if u64::from_ne_bytes(self.buf[..8].try_into().expect("8 bytes")) != k + 1 {
            return Ok(false);
        }
        let mut at = 8;
        for (i, n) in inputs.iter_mut().zip(&self.sizes) {
            i[..*n].copy_from_slice(&self.buf[at..at + n]);
            at += n;
        }
        Ok(true)
    }

    /// The shared-memory object's name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_are_found_by_step_and_an_absent_one_is_said() {
        let prefix = format!("lsinlog{}_", std::process::id());
        let mut w = InputLog::open(&prefix, "unit/a", &[8, 3]).unwrap();
        w.write(0, &[7u64.to_ne_bytes().to_vec(), vec![1, 2, 3]])
            .unwrap();
        w.write(2, &[9u64.to_ne_bytes().to_vec(), vec![4, 5, 6]])
            .unwrap();
        let mut r = InputLog::open(&prefix, "unit/a", &[8, 3]).unwrap();
        let mut got = vec![vec![0; 8], vec![0; 3]];
        assert!(r.read(2, &mut got).unwrap());
        assert_eq!(got, [9u64.to_ne_bytes().to_vec(), vec![4, 5, 6]]);
        assert!(!r.read(1, &mut got).unwrap(), "a hole is absent");
        assert!(!r.read(3, &mut got).unwrap(), "past the end is absent");
        assert!(r.read(0, &mut got).unwrap());
        assert_eq!(got[1], [1, 2, 3]);
        let _ = std::fs::remove_file(format!("/dev/shm{}", r.name()));
    }
}
