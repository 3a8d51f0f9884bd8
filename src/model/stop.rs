//! A request to stop a long computation (an evaluation, a study), shared between whoever
//! asks (a Ctrl-C handler, a binding that checks for signals while it waits) and the
//! work, which looks at it between units of work and returns a "stopped" error. Work
//! that stops leaves nothing half-written: a study's journal keeps every finished row,
//! so the run resumes where it stopped.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A shared stop flag: clones share it. Never requested until [`Stop::request`].
#[derive(Debug, Clone, Default)]
pub struct Stop(Arc<AtomicBool>);

impl Stop {
    pub fn new() -> Self {
        Self::default()
    }

    /// Ask every holder's work to stop (it does at its next check).
    pub fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    pub fn is_requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Whether `stop` (when given) has been requested.
pub fn requested(stop: Option<&Stop>) -> bool {
    stop.is_some_and(Stop::is_requested)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_request() {
        let a = Stop::new();
        let b = a.clone();
        assert!(!requested(Some(&b)) && !requested(None));
        a.request();
        assert!(b.is_requested() && requested(Some(&b)));
    }
}
