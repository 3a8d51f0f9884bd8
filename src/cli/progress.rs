//! Progress of long work on stderr: an indicatif bar on a terminal, otherwise a plain
//! line at every tenth of the work.

use std::io::IsTerminal;
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};

pub struct Progress {
    bar: Option<ProgressBar>,
    what: String,
    start: std::time::Instant,
    last_tenth: Mutex<usize>,
}

impl Progress {
    pub fn new(what: &str, total: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total as u64);
            b.set_style(
                ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            b.set_message(what.to_string());
            b
        });
        Self {
            bar,
            what: what.to_string(),
            last_tenth: Mutex::new(0),
            start: std::time::Instant::now(),
        }
    }

    /// `done` of `total` finished (callable from any thread).
    pub fn update(&self, done: usize, total: usize) {
        match &self.bar {
            Some(b) => {
                // The total is known only once the work starts (grid lines, designs).
                if b.length() != Some(total as u64) {
                    b.set_length(total as u64);
                }
                b.set_position(done as u64);
            }
            None => {
                let tenth = done * 10 / total.max(1);
                let mut last = self.last_tenth.lock().unwrap_or_else(|e| e.into_inner());
                if tenth > *last {
                    *last = tenth;
                    let elapsed = self.start.elapsed().as_secs_f64();
                    let left = elapsed * total.saturating_sub(done) as f64 / done.max(1) as f64;
                    let eta = if done < total {
                        format!(", about {left:.0} s left")
                    } else {
                        String::new()
                    };
                    eprintln!("{}: {}% ({done}/{total}{eta})", self.what, tenth * 10);
                }
            }
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
