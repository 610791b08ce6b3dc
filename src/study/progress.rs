//! How a long study tells its caller how far it has got, without knowing
//! whether a progress bar, a log or nothing at all is listening.

/// A listener for a study's progress: units of work done and what it is
/// doing now. `()` listens to nothing.
pub trait Progress: Sync {
    /// `n` more units of work done.
    fn inc(&self, n: u64);
    /// `n` more units of work to do than first said.
    fn inc_length(&self, n: u64);
    /// What the study is doing now.
    fn set_message(&self, message: String);
}

impl Progress for () {
    fn inc(&self, _: u64) {}
    fn inc_length(&self, _: u64) {}
    fn set_message(&self, _: String) {}
}
