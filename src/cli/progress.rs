//! Progress of `run` on stderr: a bar (indicatif) when stderr is a
//! terminal, one plain line per finished exercise otherwise, so that logs
//! and CI output carry no `\r` redraws.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Where progress goes.
pub(super) enum Progress {
    /// `--quiet`: nothing.
    Quiet,
    /// stderr is not a terminal: the finished-exercise lines only.
    Lines,
    /// stderr is a terminal: a bar for the running exercise, the
    /// finished-exercise lines printed above it.
    Bar(ProgressBar),
}

impl Progress {
    /// Picks the kind from `quiet` and whether stderr is a terminal.
    pub(super) fn new(quiet: bool) -> Progress {
        if quiet {
            Progress::Quiet
        } else if std::io::stderr().is_terminal() {
            let style = ProgressStyle::with_template("{prefix} [{bar:40}] {percent:>3}% {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            let bar = ProgressBar::hidden().with_style(style.progress_chars("=> "));
            bar.set_draw_target(ProgressDrawTarget::stderr());
            Progress::Bar(bar)
        } else {
            Progress::Lines
        }
    }

    /// An exercise starts: `label` names it, `steps` is its length.
    pub(super) fn start(&self, label: &str, steps: usize) {
        if let Progress::Bar(bar) = self {
            bar.set_prefix(label.to_string());
            bar.set_length(steps as u64);
            bar.reset();
        }
    }

    /// `done` steps of the running exercise are done.
    pub(super) fn step(&self, done: usize) {
        if let Progress::Bar(bar) = self {
            bar.set_position(done as u64);
        }
    }

    /// A line for the record (an exercise finished, a warning).
    pub(super) fn line(&self, text: &str) {
        match self {
            Progress::Quiet => {}
            Progress::Lines => eprintln!("{text}"),
            Progress::Bar(bar) => bar.println(text),
        }
    }

    /// All exercises ran: the bar goes away, the lines stay.
    pub(super) fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}
