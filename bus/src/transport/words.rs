//! The words of the step protocol behind one trait: the release gate, a stamp per topic, the
//! completed and declined steps, and per role lane its bound epoch, its acks and its message
//! counts (what each means: [`crate::dataflow`]). The run's shared-memory segment
//! (`segment.rs`) holds them as atomics today. A network transport carrying
//! a remote participant's steps (Zenoh, which iceoryx2 0.10 uses for its links) would be
//! another implementation: see `bus/README.md` for what it needs.

/// A word of the step protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Word {
    /// The release gate: steps released (low 56 bits) and the horizon's distance from them
    /// (high 8 bits).
    Gate,
    /// Stamp word of topic `i` (1-based in the scenario's topic order): its last sent stamp + 1.
    Stamp(usize),
    /// k + 1 once every role has acknowledged step k.
    Completed,
    /// k + 1 when the last participant of step k did not release step k + 1.
    Declined,
    /// Lane `i`: epoch of the bound process, and its shadow's + 1 in the high half.
    Bound(usize),
    /// Lane `i`: k + 1 once the bound process has acknowledged step k.
    Acked(usize),
    /// Lane `i`: k + 1 once the shadow has acknowledged step k.
    ShadowAcked(usize),
    /// Lane `i`: tick messages sent to the role.
    TicksSent(usize),
    /// Lane `i`: ack messages the role's processes sent.
    AcksSent(usize),
}

/// Where the words of the step protocol live. Every operation is atomic and, for the
/// release gate, the stamps and the completed and declined words, sequentially consistent:
/// a producer stores its stamp and then reads the others', so of two producers finishing at
/// once at least one sees the consumer ready. Lane words are acquire/release.
pub trait StepWords {
    /// The word's value.
    fn load(&self, w: Word) -> u64;
    /// Sets the word.
    fn store(&self, w: Word, value: u64);
    /// Raises the word to `value` if it is below.
    fn fetch_max(&self, w: Word, value: u64);
    /// Adds `value`; the value before.
    fn fetch_add(&self, w: Word, value: u64) -> u64;
    /// Sets the word to `new` if it is `current`: `Ok(current)`, else `Err(actual)`.
    fn compare_exchange(&self, w: Word, current: u64, new: u64) -> Result<u64, u64>;
}
