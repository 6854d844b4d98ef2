//! The study's tables in Markdown, and their place in a docs page: the text between
//! `<!-- generated: sampling-study -->` and `<!-- end -->`, replaced whole.

use std::fmt::Write;

use crate::protocol::StudyResult;
use crate::study::{Budget, Row, mean_ranks};

/// The marker line before the generated block.
pub const BEGIN: &str = "<!-- generated: sampling-study -->";
/// The marker line after it.
pub const END: &str = "<!-- end -->";

/// Every table of `study`: per task, each variant at equal K and at equal time; then the
/// mean ranks. `header` (the command and the CPU) goes first.
pub fn tables(study: &StudyResult, header: &str) -> String {
    let mut out = format!("{header}\n");
    let variants = study.variants();
    for task in &study.tasks {
        let _ = writeln!(
            out,
            "\n#### {} ({} runs per variant, baseline K = {}; smoothness: {})\n",
            task.name, task.runs, task.samples, task.smoothness
        );
        out.push_str(
            "| variant | success | mean cost | smoothness | ms/solve | K at equal time | success | mean cost | smoothness | ms/solve (x baseline) |\n\
             |---|---|---|---|---|---|---|---|---|---|\n",
        );
        let baseline_ms = study
            .row(&task.name, "baseline", Budget::EqualTime)
            .map_or(f64::NAN, |r| r.summary.median_ms);
        for v in &variants {
            let (Some(k), Some(t)) = (
                study.row(&task.name, v, Budget::EqualSamples),
                study.row(&task.name, v, Budget::EqualTime),
            ) else {
                continue;
            };
            let _ = writeln!(
                out,
                "| {v} | {} | {} | {} (x{:.2}) |",
                cells(k),
                t.samples,
                cells(t),
                t.summary.median_ms / baseline_ms
            );
        }
    }
    let names: Vec<&str> = study.tasks.iter().map(|t| t.name.as_str()).collect();
    let at_k = mean_ranks(&study.rows, &names, &variants, Budget::EqualSamples);
    let at_time = mean_ranks(&study.rows, &names, &variants, Budget::EqualTime);
    out.push_str(
        "\n#### Mean rank over the tasks (1 best; by success, then mean cost)\n\n\
         | variant | equal K | equal time |\n|---|---|---|\n",
    );
    let mut order: Vec<usize> = (0..variants.len()).collect();
    order.sort_by(|&a, &b| at_time[a].total_cmp(&at_time[b]));
    for i in order {
        let _ = writeln!(out, "| {} | {:.2} | {:.2} |", variants[i], at_k[i], at_time[i]);
    }
    let _ = writeln!(
        out,
        "\nSingles by mean rank at equal K: {}. Pairs run: {}.",
        study.singles_ranked.join(", "),
        study.combined.join(", ")
    );
    out
}

/// success, mean cost, smoothness and median ms of one row, as table cells (the last
/// without its closing bar).
fn cells(row: &Row) -> String {
    let s = &row.summary;
    format!(
        "{:.0} % | {} | {:.4} | {:.3}",
        100.0 * s.success_rate,
        significant(s.mean_cost),
        s.smoothness,
        s.median_ms
    )
}

/// `x` with four significant digits.
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// `page` with its generated block replaced by `block`; an error when the markers are
/// missing or out of order.
pub fn replace_block(page: &str, block: &str) -> Result<String, String> {
    let start = page.find(BEGIN).ok_or(format!("no `{BEGIN}` line"))? + BEGIN.len();
    let end = page[start..].find(END).ok_or(format!("no `{END}` after `{BEGIN}`"))? + start;
    Ok(format!("{}\n{}\n{}", &page[..start], block.trim_end(), &page[end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_block_is_replaced_whole() {
        let page = format!("intro\n{BEGIN}\nold\nold\n{END}\nafter\n");
        let new = replace_block(&page, "new\n").unwrap();
        assert_eq!(new, format!("intro\n{BEGIN}\nnew\n{END}\nafter\n"));
        assert_eq!(replace_block(&new, "new").unwrap(), new);
        assert!(replace_block("no markers", "x").unwrap_err().contains("generated"));
        assert!(replace_block(&format!("{END}\n{BEGIN}\n"), "x").is_err());
    }

    #[test]
    fn four_significant_digits() {
        assert_eq!(significant(1234.567), "1235");
        assert_eq!(significant(0.012345), "0.01235");
        assert_eq!(significant(12.3456), "12.35");
    }
}
