//! The progress bar of a run on a terminal: simulated time, steps, steps/s and the time left,
//! redrawn at most ten times a second. `tlsph run` draws it on stderr, and so does the Python
//! module's `tlsph.run(case, progress=True)`.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};
use tlsph::output::Progress;

/// The shortest time between two redraws.
const REDRAW: Duration = Duration::from_millis(100);

/// The bar of one run.
pub struct Bar {
    bar: ProgressBar,
    end_time: f64,
    started: Instant,
    last_draw: Instant,
}

impl Bar {
    /// The bar of a run to `end_time` (s) on stderr, where stderr is a terminal; `None`
    /// elsewhere (a log, a pipe, a notebook).
    pub fn on_terminal(end_time: f64) -> Option<Bar> {
        if !std::io::stderr().is_terminal() {
            return None;
        }
        let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {percent:>3}%  t = {msg}  [{elapsed_precise} elapsed, ETA {eta_precise}]",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        let now = Instant::now();
        Some(Bar {
            bar,
            end_time,
            started: now,
            last_draw: now,
        })
    }

    /// Shows the run's progress `p`, unless the bar was drawn less than 0.1 s ago.
    pub fn update(&mut self, p: &Progress) {
        if self.last_draw.elapsed() < REDRAW {
            return;
        }
        self.last_draw = Instant::now();
        let end = self.end_time;
        let rate = p.steps as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        self.bar
            .set_position((1000.0 * p.time / end).min(1000.0) as u64);
        self.bar.set_message(format!(
            "{:.3} us / {:.3} us, step {}, {:.0} steps/s",
            p.time * 1e6,
            end * 1e6,
            p.steps,
            rate
        ));
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
