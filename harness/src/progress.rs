//! The runners' progress bar over episodes.

use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar over `total` episodes (hidden when stderr is not a terminal).
pub fn progress_bar(total: usize) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} episodes ({eta} left)")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    bar
}
