//! The one progress bar of the CLI: an indicatif bar on stderr, drawn only
//! when stderr is a terminal, fed by the library's progress callbacks
//! (`raygait::solvers::progress`).

use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use std::fmt::Write;
use std::io::IsTerminal;
use std::sync::OnceLock;

/// A progress bar counting `unit`s, drawn from the first update on (so a
/// run that reports nothing shows nothing) and only when stderr is a
/// terminal.
pub struct Bar {
    unit: &'static str,
    bar: OnceLock<ProgressBar>,
}

impl Bar {
    /// A bar over work counted in `unit`s ("cells", "evaluations").
    pub fn new(unit: &'static str) -> Bar {
        Bar {
            unit,
            bar: OnceLock::new(),
        }
    }

    fn make(&self) -> ProgressBar {
        if !std::io::stderr().is_terminal() {
            return ProgressBar::hidden();
        }
        let unit = self.unit;
        let template = format!(
            "{{bar:40}} {{pos}}/{{len}} {unit}  {{rate}}  elapsed {{elapsed}}  left {{eta}}"
        );
        let style = ProgressStyle::with_template(&template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .with_key("rate", move |s: &ProgressState, w: &mut dyn Write| {
                // A write into the bar's own line buffer cannot fail.
                let _ = w.write_str(&rate(s.per_sec(), unit));
            });
        let bar = ProgressBar::new(0);
        bar.set_style(style);
        bar
    }

    /// The library's callback: `done` of `total` items finished.
    pub fn update(&self, done: usize, total: usize) {
        let bar = self.bar.get_or_init(|| self.make());
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    }

    /// Removes the bar, so the results print on a clean line.
    pub fn finish(&self) {
        if let Some(bar) = self.bar.get() {
            bar.finish_and_clear();
        }
    }
}

/// A rate as people read it: three significant figures at most, e.g.
/// "303 cells/s", "12.5 cells/s", "0.84 cells/s".
fn rate(per_sec: f64, unit: &str) -> String {
    if !per_sec.is_finite() {
        return format!("- {unit}/s");
    }
    let digits = match per_sec.abs() {
        r if r >= 100.0 => 0,
        r if r >= 10.0 => 1,
        _ => 2,
    };
    format!("{per_sec:.digits$} {unit}/s")
}

/// A spinner for work whose length is not known ahead (a fit's solver
/// steps): it ticks on its own from the start, so a long silent stage
/// still shows the clock, and counts `unit`s with their rate. Drawn only
/// when stderr is a terminal.
pub struct Spinner {
    bar: ProgressBar,
}

impl Spinner {
    /// A spinner counting `unit`s, showing `stage` until the first step.
    pub fn start(unit: &'static str, stage: &str) -> Spinner {
        if !std::io::stderr().is_terminal() {
            return Spinner::hidden();
        }
        let template =
            format!("{{spinner}} {{msg}}  {{pos}} {unit}  {{rate}}  elapsed {{elapsed}}");
        let style = ProgressStyle::with_template(&template)
            .unwrap_or_else(|_| ProgressStyle::default_spinner())
            .with_key("rate", move |s: &ProgressState, w: &mut dyn Write| {
                let _ = w.write_str(&rate(s.per_sec(), unit));
            });
        let bar = ProgressBar::new_spinner();
        bar.set_style(style);
        bar.set_message(stage.to_string());
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        Spinner { bar }
    }

    /// A spinner that draws nothing (when something else reports progress).
    pub fn hidden() -> Spinner {
        Spinner {
            bar: ProgressBar::hidden(),
        }
    }

    /// One more `unit` done, in `stage`.
    pub fn step(&self, stage: &str) {
        if self.bar.message() != stage {
            self.bar.set_message(stage.to_string());
        }
        self.bar.inc(1);
    }

    /// Removes the spinner, so the results print on a clean line.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Runs `work` with a bar counting `unit`, handing it the bar's progress
/// callback, and clears the bar when the work ends (however it ends).
pub fn with_bar<T>(
    unit: &'static str,
    work: impl FnOnce(&(dyn Fn(usize, usize) + Sync)) -> T,
) -> T {
    let bar = Bar::new(unit);
    let out = work(&|done, total| bar.update(done, total));
    bar.finish();
    out
}

#[cfg(test)]
mod tests {
    use super::rate;

    #[test]
    fn rates_read_with_at_most_three_significant_figures() {
        assert_eq!(rate(302.5625, "cells"), "303 cells/s");
        assert_eq!(rate(12.4567, "evaluations"), "12.5 evaluations/s");
        assert_eq!(rate(0.8412, "cells"), "0.84 cells/s");
        assert_eq!(rate(f64::INFINITY, "cells"), "- cells/s");
    }
}
